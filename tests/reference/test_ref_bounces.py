"""max_bounces B <-> Mitsuba max_depth B + 1, in a closed analytic scene.

The camera sits at the centre of a closed, inward-facing sphere that emits Le = 1 and is a
near-perfect mirror (metallic 1, roughness 0 so alpha = 1e-4, base colour c = 0.5). Every ray
from the centre meets the sphere at normal incidence and a mirror sends it back through the
centre, so each vertex multiplies by Schlick's F(1) = f0 = c: with B bounces the radiance is
the geometric series Le (1 + c + ... + c^B) = (1 - c^(B + 1)) / (1 - c).

The tolerance is absolute (1e-3), not a z-test: GGX at alpha = 1e-4 keeps all but ~1e-4 of the
energy, a known bias far below the 0.0625 step between B = 3 and B = 4.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.ground_truth import render_reference
from scenes.model import Camera, Material
from scenes.settings import RenderSettings
from tests.helpers import reference_scenes

C = 0.5
TOL = 1e-3


def series(b: int) -> float:
    return (1.0 - C ** (b + 1)) / (1.0 - C)


@pytest.fixture(scope="module")
def renders(tmp_path_factory):
    mat = Material(
        name="mirror",
        base_color=(C, C, C, 1.0),
        metallic=1.0,
        roughness=0.0,
        emissive=(1.0, 1.0, 1.0),
    )
    cam = Camera(to_world=np.eye(4), yfov=math.radians(60))
    scene = reference_scenes.scene_of([reference_scenes.uv_sphere(inward=True)], [mat], cam)
    cache = tmp_path_factory.mktemp("cache")
    return {
        b: render_reference(
            scene, RenderSettings(8, 8, spp=64, max_bounces=b), replicates=4, cache_dir=cache
        )
        for b in range(4)
    }


def matches(result, expected: float) -> bool:
    return bool(np.all(np.abs(result.mean - expected) < TOL + 6 * np.sqrt(result.variance_of_mean)))


@pytest.mark.parametrize("bounces", [0, 1, 2, 3])
def test_geometric_series(renders, bounces):
    assert matches(renders[bounces], series(bounces))


def test_max_depth_is_bounces_plus_one(renders):
    from reference.exporter import export_dict

    for b, result in renders.items():
        assert result.info["settings"]["max_bounces"] == b
    scene_dict = export_dict(reference_scenes.furnace_scene(),
                             RenderSettings(4, 4, 1, max_bounces=3))
    assert scene_dict["integrator"]["max_depth"] == 4
    assert scene_dict["integrator"]["rr_depth"] > 4


@pytest.mark.parametrize("bounces", [1, 2, 3])
def test_an_off_by_one_mapping_would_be_caught(renders, bounces):
    """Companion: the check rejects the neighbouring depths' expectations."""
    assert not matches(renders[bounces], series(bounces - 1))
    assert not matches(renders[bounces], series(bounces + 1))
