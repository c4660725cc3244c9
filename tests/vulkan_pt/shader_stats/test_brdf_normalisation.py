"""Integrals of the BRDF: each lobe's pdf integrates to 1 with the rejected mass counted; the
sampler's Monte Carlo albedo (mean weight) agrees with the quadrature albedo; the albedo obeys
the energy bound the model guarantees (oracle/shader_checks/brdf_checks.py)."""

from __future__ import annotations

import pytest
from ss_helpers import mutants

from oracle.shader_checks import brdf_checks
from oracle.shader_checks.chi2_grid import full_grid, run_point, select
from oracle.stats.corrections import sidak
from vulkan_pt.harness.kernels import BrdfKernels

LOBES = ("diffuse", "specular", "combined")


@pytest.mark.parametrize("lobe", LOBES)
def test_normalisation(grid_results, grid_config, lobe):
    res = brdf_checks.normalisation(grid_results, grid_config.samples, lobe)
    print(res)
    assert res.passed, str(res)


def _until(kernels, points, grid_config, check) -> bool:
    """Runs grid points on ``kernels`` until ``check(results)`` fails; True if it did."""
    level = sidak(grid_config.alpha, len(full_grid()))
    results = []
    for p in points:
        results.append(run_point(kernels, p, grid_config, level))
        if not check(results).passed:
            return True
    return False


def _normalisation_rejects(ctx, mutant, grid_config, lobe):
    kernels = BrdfKernels(ctx, mutant)
    assert _until(kernels, select(full_grid(), lobe=lobe), grid_config,
                  lambda rs: brdf_checks.normalisation(rs, grid_config.samples, lobe))


@mutants("normalisation_diffuse")
def test_normalisation_diffuse_rejects(ctx, mutant, grid_config):
    _normalisation_rejects(ctx, mutant, grid_config, "diffuse")


@mutants("normalisation_specular")
def test_normalisation_specular_rejects(ctx, mutant, grid_config):
    _normalisation_rejects(ctx, mutant, grid_config, "specular")


@mutants("normalisation_combined")
def test_normalisation_combined_rejects(ctx, mutant, grid_config):
    _normalisation_rejects(ctx, mutant, grid_config, "combined")


def test_albedo_mc(grid_results):
    res = brdf_checks.albedo_mc(grid_results)
    print(res)
    assert res.passed, str(res)


@mutants("albedo_mc")
def test_albedo_mc_rejects(ctx, mutant, grid_config):
    kernels = BrdfKernels(ctx, mutant)
    points = select(full_grid(), lobe="combined")
    assert _until(kernels, points, grid_config,
                  lambda rs: brdf_checks.albedo_mc(rs, n_tests=len(points)))


def test_albedo_bound(albedos):
    res = brdf_checks.albedo_bound(albedos)
    print(res)
    assert res.passed, str(res)


@mutants("albedo_bound")
def test_albedo_bound_rejects(ctx, mutant, grid_config):
    kernels = BrdfKernels(ctx, mutant)
    for p in brdf_checks.albedo_points():
        if not brdf_checks.albedo_bound(
                {p: brdf_checks.albedo_quadrature(kernels, p, grid_config)}).passed:
            return
    pytest.fail("the albedo bound held for the mutant at every point")
