"""MIS: the power heuristic, and the closest-hit's env NEE, BRDF continuation and the miss
shader's MIS, called in a compute kernel through the include functions the stages call
(vulkan_pt/harness/glsl/shading_mis.comp) and checked against fresh evaluations of the light and
BRDF pdfs at 200k random shading points (oracle/shader_checks/mis_checks.py)."""

from __future__ import annotations

import numpy as np
import pytest
from ss_helpers import mutants

from oracle.shader_checks import mis_checks
from vulkan_pt.harness.kernels import MisKernels, ShadingMisKernels


@pytest.fixture(scope="module")
def table():
    return mis_checks.mis_env_table()


@pytest.fixture(scope="module")
def shading(ctx, table, shader_dir):
    return mis_checks.run_shading(ShadingMisKernels(ctx, table, shader_dir))


def _shade(ctx, table, shader_dir):
    return mis_checks.run_shading(ShadingMisKernels(ctx, table, shader_dir))


def _weights_sum(ctx, table, shader_dir, out=None):
    if out is None:
        out = _shade(ctx, table, shader_dir)
    return (mis_checks.power_heuristic_sum(MisKernels(ctx, shader_dir)),
            mis_checks.weights_sum_at_light(out, mis_checks.well_conditioned(out, table)))


def test_weights_sum_to_one(ctx, table, shading, shader_dir):
    synthetic, at_light = _weights_sum(ctx, table, shader_dir, shading)
    print(synthetic, at_light, sep="\n")
    assert synthetic.passed, str(synthetic)
    assert at_light.passed, str(at_light)


@mutants("mis_weights_sum")
def test_weights_sum_rejects(ctx, table, mutant):
    synthetic, at_light = _weights_sum(ctx, table, mutant)
    assert not (synthetic.passed and at_light.passed)


def test_nee_uses_fresh_pdfs(table, shading):
    res = mis_checks.nee_pdfs(shading, mis_checks.well_conditioned(shading, table))
    print(res)
    assert res.passed, str(res)


@mutants("mis_nee_pdfs")
def test_nee_pdfs_rejects(ctx, table, mutant):
    out = _shade(ctx, table, mutant)
    assert not mis_checks.nee_pdfs(out, mis_checks.well_conditioned(out, table)).passed


def test_env_hit_uses_the_combined_pdf(shading):
    res = mis_checks.continuation(shading)
    print(res)
    assert res.passed, str(res)


@mutants("mis_continuation")
def test_env_hit_pdf_rejects(ctx, table, mutant):
    assert not mis_checks.continuation(_shade(ctx, table, mutant)).passed


def test_mis_strict_near_poles_and_row_edges(shading):
    everywhere = np.ones(len(shading["light"]), dtype=bool)
    nee = mis_checks.nee_pdfs(shading, everywhere)
    total = mis_checks.weights_sum_at_light(shading, everywhere)
    print(nee, total, sep="\n")
    assert nee.passed and total.passed
