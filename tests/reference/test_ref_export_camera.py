"""The exported camera: an off-centre emissive quad lands exactly where the contract's camera
(glTF -Z forward, vertical fov, aspect = W / H, y = 0 the top row) projects it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.ground_truth import render_reference
from scenes.model import Camera, Material
from scenes.settings import RenderSettings
from tests.helpers import reference_scenes

W, H = 48, 32
COLOUR = (1.0, 0.5, 0.25)


def emissive(colour=COLOUR, **kw) -> Material:
    return Material(name="light", base_color=(0, 0, 0, 1), metallic=0.0, emissive=colour, **kw)


def coverage(corners_world: np.ndarray, cam: Camera, sub: int = 16) -> np.ndarray:
    """Fraction of each pixel whose primary rays (contract: NDC (2u - 1, 1 - 2v)) hit the
    convex planar polygon ``corners_world`` (counter-clockwise), by sub-pixel sampling."""
    inv = np.linalg.inv(cam.to_world)
    c = (inv[:3, :3] @ corners_world.T).T + inv[:3, 3]  # camera space, looking along -Z
    t = math.tan(0.5 * cam.yfov)
    proj = np.stack([c[:, 0] / (-c[:, 2] * t * (W / H)), c[:, 1] / (-c[:, 2] * t)], -1)
    j = (np.arange(sub) + 0.5) / sub
    u = ((np.arange(W)[:, None] + j[None]).reshape(-1)) / W
    v = ((np.arange(H)[:, None] + j[None]).reshape(-1)) / H
    x, y = np.meshgrid(2 * u - 1, 1 - 2 * v)
    inside = np.ones_like(x, dtype=bool)
    for a, b in zip(proj, np.roll(proj, -1, axis=0), strict=True):
        inside &= (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) >= 0
    return inside.reshape(H, sub, W, sub).mean(axis=(1, 3))


CAMERAS = {
    "identity": Camera(to_world=np.eye(4), yfov=math.radians(60)),
    "look_at": Camera(
        to_world=reference_scenes.look_at((3.0, 2.0, 1.0), (0.5, 0.0, -5.0)), yfov=math.radians(45)
    ),
}


@pytest.mark.parametrize("name", sorted(CAMERAS))
def test_off_centre_quad_lands_where_projected(name):
    cam = CAMERAS[name]
    quad = reference_scenes.quad(center=(1.5, 1.0, -5.0), right=(0.5, 0, 0), up=(0, 0.4, 0))
    if name == "look_at":  # face the camera so that the front face is seen
        quad = reference_scenes.quad(center=(1.5, 1.0, -5.0), right=(0.6, 0, 0.3), up=(0, 0.4, 0))
    scene = reference_scenes.scene_of([quad], [emissive()], cam)
    result = render_reference(scene, RenderSettings(W, H, spp=64, max_bounces=0), replicates=2)
    cov = coverage(quad.positions.astype(np.float64), cam)
    inside, outside = cov == 1.0, cov == 0.0
    assert inside.sum() >= 6, "the quad must cover whole pixels"
    assert outside.sum() > W * H / 2
    # the quad is off-centre: its pixels are all on one side of the image centre
    ys, xs = np.nonzero(cov > 0)
    assert xs.min() > W / 2 or xs.max() < W / 2 or ys.max() < H / 2
    np.testing.assert_array_equal(result.mean[inside], np.tile(COLOUR, (inside.sum(), 1)))
    np.testing.assert_array_equal(result.mean[outside], 0.0)
    partial = ~inside & ~outside
    # partly covered pixels: mean of 128 Bernoulli(coverage) draws, 6 sigma
    sd = np.sqrt(cov * (1 - cov) / 128) + 1e-3
    assert np.all(np.abs(result.mean[..., 0] - cov)[partial] < 6 * sd[partial])


def test_coverage_check_fails_for_a_mirrored_camera():
    """Companion: the same comparison against a camera mirrored left-right (the classic
    diag(-1, 1, -1) omission) must fail."""
    cam = CAMERAS["identity"]
    quad = reference_scenes.quad(center=(1.5, 1.0, -5.0), right=(0.5, 0, 0), up=(0, 0.4, 0))
    scene = reference_scenes.scene_of([quad], [emissive()], cam)
    result = render_reference(scene, RenderSettings(W, H, spp=16, max_bounces=0), replicates=2)
    mirrored = coverage(quad.positions.astype(np.float64), cam)[:, ::-1]
    assert not np.array_equal(result.mean[mirrored == 1.0][:, 0], np.ones((mirrored == 1.0).sum()))
