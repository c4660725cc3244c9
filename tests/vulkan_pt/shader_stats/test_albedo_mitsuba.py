"""The GLSL BRDF's directional albedo (quadrature of brdf_eval cos) against the Mitsuba
plugin's (the mean weight of its own sampler, 200k samples per point) at the albedo points:
150 = roughness x theta x {white, orange, black dielectric; white, orange metal}. This is what
binds the two renderers' BRDFs. Tolerance per channel: z * standard error (Šidák over 450
channel tests at family level 0.01, z = 4.4) + 3e-4 relative (the quadrature)."""

from __future__ import annotations

import numpy as np
import pytest
from ss_helpers import mutants
from ss_mitsuba_albedo import MitsubaAlbedo

from oracle.shader_checks import brdf_checks
from oracle.shader_checks.chi2_grid import COLOURS
from oracle.stats.checks import CheckResult
from oracle.stats.corrections import sidak_z
from vulkan_pt.harness.kernels import BrdfKernels

SAMPLES = 200_000


@pytest.fixture(scope="session")
def plugin_albedos():
    try:
        m = MitsubaAlbedo()
    except ImportError as e:
        pytest.skip(f"the Mitsuba plugin reference/gltf_bsdf.py is not importable: {e}")
    return {p: m.albedo(COLOURS[p.colour], p.metallic, p.roughness, p.theta_deg, SAMPLES,
                        p.seed) for p in brdf_checks.albedo_points()}


def compare(glsl: dict, plugin: dict, n_tests: int) -> CheckResult:
    z = sidak_z(brdf_checks.ALPHA, 3 * n_tests)
    worst, where, fails = 0.0, "", []
    for p, a in glsl.items():
        ref = plugin[p]
        tol = z * ref.se + brdf_checks.ALBEDO_RTOL * np.abs(ref.mean) + 1e-7
        score = float(np.max(np.abs(np.asarray(a) - ref.mean) / tol))
        if not score <= 1.0:
            fails.append(p.key)
        if score > worst:
            worst = score
            where = f"{p.key} (GLSL {np.round(a, 5)}, Mitsuba {np.round(ref.mean, 5)})"
    return CheckResult("albedo_mitsuba", not fails,
                       f"worst |GLSL - Mitsuba| / tolerance = {worst:.3f} at {where}; failing: "
                       f"{fails[:5]}", worst)


def test_albedo_matches_mitsuba(albedos, plugin_albedos):
    res = compare(albedos, plugin_albedos, len(albedos))
    print(res)
    assert res.passed, str(res)


@mutants("albedo_mitsuba")
def test_albedo_mitsuba_rejects(ctx, mutant, grid_config, plugin_albedos):
    kernels = BrdfKernels(ctx, mutant)
    n = len(plugin_albedos)
    for p in brdf_checks.albedo_points():
        a = brdf_checks.albedo_quadrature(kernels, p, grid_config)
        if not compare({p: a}, plugin_albedos, n).passed:
            return
    pytest.fail("the mutant's albedo matched Mitsuba's at every point")
