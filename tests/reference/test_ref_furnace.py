"""White furnace: a white metallic sphere (roughness 0.5) under a uniform unit environment.

Convex, so every pixel on the sphere is the directional albedo E(n.v) of the BRDF, which an
independent deterministic quadrature of the contract's formula
(tests/helpers/albedo_quadrature.py) predicts. E < 1 for a
metal (GGX single scattering loses energy), so the image must be <= 1 everywhere. (A white
*dielectric* is not bounded by 1: the compact glTF form reaches ~1.01 at n.v = 0.5.)

Test: oracle.stats.one_sample.compare_to_expectation (the masked region's mean and every pixel,
each a one-sample t over K = 16 independent replicates), family-wise level 1e-3.
"""

from __future__ import annotations

import numpy as np
import pytest

from oracle.stats.one_sample import compare_to_expectation
from reference.ground_truth import render_reference
from scenes.settings import RenderSettings
from tests.helpers import reference_scenes
from tests.helpers.albedo_quadrature import expected_sphere_image, sphere_view_cosines

W = H = 32
K = 16
ROUGHNESS = 0.5
ALPHA = 1e-3


@pytest.fixture(scope="module")
def furnace(tmp_path_factory):
    scene = reference_scenes.furnace_scene(metallic=1.0, roughness=ROUGHNESS)
    scene.meshes[0] = reference_scenes.uv_sphere(n_lon=128, n_lat=64)
    settings = RenderSettings(W, H, spp=64, max_bounces=3)
    result = render_reference(
        scene, settings, replicates=K, cache_dir=tmp_path_factory.mktemp("cache")
    )
    cosines = sphere_view_cosines(W, H, scene.camera.yfov, distance=4.0)
    # pixels entirely on the sphere and away from the silhouette (tessellation)
    mask = np.isfinite(cosines).all(-1) & (np.nan_to_num(cosines, nan=0.0).min(-1) > 0.2)
    return result, cosines, mask


def test_furnace_never_exceeds_one(furnace):
    result, _, _ = furnace
    assert result.nonfinite_pixels == [0] * K and result.negative_pixels == [0] * K
    sd = np.sqrt(result.variance_of_mean)
    assert np.all(result.mean - 4.0 * sd <= 1.0 + 1e-6)
    assert np.all(result.mean[0, 0] == 1.0)  # directly seen env, exactly


def test_furnace_matches_quadrature_of_the_formula(furnace):
    result, cosines, mask = furnace
    expected = expected_sphere_image(cosines, 1.0, 1.0, ROUGHNESS**2)
    verdict = compare_to_expectation(result.images, expected[..., None], ALPHA, mask)
    assert mask.sum() > 400
    assert verdict.passed, str(verdict)


def test_furnace_check_rejects_a_wrong_formula(furnace):
    """Companion: alpha = roughness instead of roughness^2 (a classic slip) must be caught."""
    result, cosines, mask = furnace
    wrong = expected_sphere_image(cosines, 1.0, 1.0, ROUGHNESS)
    assert not compare_to_expectation(result.images, wrong[..., None], ALPHA, mask).passed
    # and a subtler one: 1% too much energy
    right = expected_sphere_image(cosines, 1.0, 1.0, ROUGHNESS**2)
    assert not compare_to_expectation(result.images, 1.01 * right[..., None], ALPHA, mask).passed


def test_directional_albedo_quadrature_is_converged():
    from tests.helpers.albedo_quadrature import directional_albedo

    for nv in (0.05, 0.5, 1.0):
        a = directional_albedo(nv, 1.0, 1.0, ROUGHNESS**2, n=192)
        b = directional_albedo(nv, 1.0, 1.0, ROUGHNESS**2, n=384)
        assert abs(a - b) < 1e-4
    # the module docstring's claim: the compact form gains energy for a white dielectric
    assert directional_albedo(0.5, 1.0, 0.0, 0.25) > 1.005
