"""Chi-square of BRDF direction sampling against the lobe pdfs, over the issue's grid
(oracle/shader_checks/chi2_grid.py documents the grid, the domain and the near-delta handling).
One family-wise level, 0.01, Šidák-corrected over all 185 points."""

from __future__ import annotations

import pytest
from ss_helpers import mutants

from oracle.shader_checks.chi2_grid import full_grid, run_grid, select
from vulkan_pt.harness.kernels import BrdfKernels


def _report(results) -> str:
    bad = [r for r in results if not r.passed]
    lines = [f"{r.point.key}: p = {r.p_value:.3g} < {r.level:.3g} (statistic {r.statistic:.1f}, "
             f"dof {r.dof}) {'; '.join(r.notes)}; tables: {r.dump}" for r in bad]
    return "\n".join(lines)


@pytest.mark.parametrize("lobe", ["diffuse", "specular", "combined"])
def test_chi2(grid_results, lobe):
    results = [r for r in grid_results if r.point.lobe == lobe]
    assert results
    assert all(r.passed for r in results), _report(results)
    assert all(r.dof >= 1 for r in results)


def _companion(ctx, mutant, grid_config, lobe):
    kernels = BrdfKernels(ctx, mutant)
    results = run_grid(kernels, select(full_grid(), lobe=lobe), grid_config,
                       stop_on_failure=True)
    assert not results[-1].passed, f"{lobe} chi-square accepted the mutant at every point"


@mutants("chi2_diffuse")
def test_chi2_diffuse_rejects(ctx, mutant, grid_config):
    _companion(ctx, mutant, grid_config, "diffuse")


@mutants("chi2_specular")
def test_chi2_specular_rejects(ctx, mutant, grid_config):
    _companion(ctx, mutant, grid_config, "specular")


@mutants("chi2_combined")
def test_chi2_combined_rejects(ctx, mutant, grid_config):
    _companion(ctx, mutant, grid_config, "combined")
