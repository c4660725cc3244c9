"""Emitter sidedness (docs/conventions.md "Lights"): a double-sided emissive material emits from
both faces (glTF ``doubleSided``), a single-sided one only from its front.

Mitsuba side: the ``two_sided_area`` plugin seen directly from both sides, its sampling methods
against each other, and NEE + BSDF sampling under MIS (``path`` and ``volpath``): a floor lit by
a double-sided emitter facing away must match the same emitter facing it as a stock one-sided
``area``. Cross-renderer: the ``emitter_sides`` corpus scene passes `vpt validate`'s check, and
fails it when the exporter falls back to the one-sided ``area`` for double-sided materials (the
old behaviour).
"""

from __future__ import annotations

import math

import drjit as dr
import mitsuba as mi
import numpy as np
import pytest

from oracle.stats.image_test import compare_images
from oracle.verdicts.image.validate import (
    SUITE_ALPHA,
    ValidateOptions,
    corpus,
    scene_alpha,
    validate_scene,
)
from reference import exporter
from reference.ground_truth import render_reference
from scenes.model import AlphaMode, Camera, Material, Texture, TextureRef
from scenes.settings import RenderSettings
from tests.helpers import reference_scenes
from tests.helpers.paths import SCENES

RADIANCE = (2.0, 1.0, 0.5)
SCENE = SCENES / "emitter_sides.json"
ALPHA = 1e-3


def _emitter(double_sided: bool) -> Material:
    return Material(name="emitter", base_color=(0.0, 0.0, 0.0, 1.0), emissive=RADIANCE,
                    double_sided=double_sided)


def _panel_scene(double_sided: bool, facing_camera: bool):
    """A 2 x 2 emissive quad at z = -3 filling a 30 deg view, front or back towards the camera."""
    right = (1.0, 0.0, 0.0) if facing_camera else (-1.0, 0.0, 0.0)
    panel = reference_scenes.quad((0.0, 0.0, -3.0), right, (0.0, 1.0, 0.0))
    cam = Camera(to_world=np.eye(4), yfov=math.radians(30.0))
    return reference_scenes.scene_of([panel], [_emitter(double_sided)], cam)


@pytest.mark.parametrize("double_sided,facing_camera,expected", [
    (True, True, RADIANCE), (True, False, RADIANCE),
    (False, True, RADIANCE), (False, False, (0.0, 0.0, 0.0)),
], ids=["double-front", "double-back", "single-front", "single-back"])
def test_seen_directly(double_sided, facing_camera, expected):
    settings = RenderSettings(8, 8, spp=4, max_bounces=0)
    result = render_reference(_panel_scene(double_sided, facing_camera), settings, replicates=2,
                              use_cache=False)
    np.testing.assert_allclose(result.mean, np.broadcast_to(expected, result.mean.shape),
                               atol=1e-6)


@pytest.fixture(scope="module")
def loaded_scenes():
    """Mitsuba scenes by double_sided, kept alive: an emitter holds a bare pointer to its shape."""
    settings = RenderSettings(4, 4, spp=1, max_bounces=0)
    return {ds: mi.load_dict(exporter.export_dict(_panel_scene(ds, True), settings))
            for ds in (False, True)}


@pytest.mark.parametrize("z", [-1.0, -5.0], ids=["in-front", "behind"])
def test_sampling_methods_agree(loaded_scenes, z):
    """From either side: sample_direction's pdf = pdf_direction, weight x pdf = eval_direction
    = the radiance, and the mean weight = L x the quad's solid angle (same on both sides)."""
    emitter = loaded_scenes[True].emitters()[0]
    n = 4096
    rng = np.random.default_rng(7)
    it = dr.zeros(mi.Interaction3f, n)
    it.p = mi.Point3f(0.3, -0.2, z)  # 2 units from the quad's plane z = -3
    ds, weight = emitter.sample_direction(it, mi.Point2f(rng.random(n), rng.random(n)))
    pdf = np.asarray(ds.pdf)
    weight, value = np.asarray(weight), np.asarray(emitter.eval_direction(it, ds))
    assert np.all(pdf > 0)
    np.testing.assert_allclose(np.asarray(emitter.pdf_direction(it, ds)), pdf, rtol=1e-5)
    radiance = np.broadcast_to(np.asarray(RADIANCE)[:, None], value.shape)
    np.testing.assert_allclose(value, radiance, rtol=1e-6)
    np.testing.assert_allclose(weight * pdf, value, rtol=1e-5)
    solid_angle = _rect_solid_angle(x=(-1.3, 0.7), y=(-0.8, 1.2), dist=2.0)
    np.testing.assert_allclose(weight.mean(axis=1), np.multiply(RADIANCE, solid_angle), rtol=0.02)


def _rect_solid_angle(x: tuple[float, float], y: tuple[float, float], dist: float) -> float:
    """Solid angle of the axis-aligned rectangle x0..x1, y0..y1 at ``dist`` (corner formula)."""
    def corner(a: float, b: float) -> float:
        return math.atan(a * b / (dist * math.sqrt(a * a + b * b + dist * dist)))
    return (corner(x[1], y[1]) - corner(x[0], y[1]) - corner(x[1], y[0]) + corner(x[0], y[0]))


def test_single_sided_stays_area_and_black_behind(loaded_scenes):
    emitter = loaded_scenes[False].emitters()[0]
    assert "AreaLight" in str(emitter)
    it = dr.zeros(mi.Interaction3f, 16)
    it.p = mi.Point3f(0.0, 0.0, -5.0)
    _, weight = emitter.sample_direction(it, mi.Point2f(0.5, 0.5))
    assert not np.any(np.asarray(weight))


def test_sample_ray_emits_both_sides(loaded_scenes):
    """sample_ray (light tracing): half the rays per side, mean weight = the power 2 pi A L."""
    emitter = loaded_scenes[True].emitters()[0]
    n = 1 << 14
    u = np.random.default_rng(3).random((5, n))
    ray, weight = emitter.sample_ray(0.0, mi.Float(u[0]), mi.Point2f(u[1], u[2]),
                                     mi.Point2f(u[3], u[4]))
    back = np.asarray(ray.d)[2] < 0  # the quad faces +z
    assert abs(back.mean() - 0.5) < 0.02
    power = 2.0 * math.pi * 4.0 * np.asarray(RADIANCE)  # area 4
    np.testing.assert_allclose(np.asarray(weight).mean(axis=1), power, rtol=1e-5)


def _stripes() -> Texture:
    """Emission varying along u only: the same in world space when the quad is flipped in v."""
    px = np.full((2, 8, 4), 255, dtype=np.uint8)
    px[:, 4:, :3] = 64
    return Texture(name="stripes", pixels=px, srgb=True)


def _floor_scene(double_sided: bool, towards: bool, half: float, height: float,
                 alpha_mode: AlphaMode, textured: bool):
    """A diffuse floor under a horizontal emissive quad, front face down (towards) or up."""
    up = (0.0, 0.0, half) if towards else (0.0, 0.0, -half)  # front = cross(right, up)
    light = reference_scenes.quad((0.0, height, 0.0), (half, 0.0, 0.0), up, material=0)
    floor = reference_scenes.quad((0.0, 0.0, 0.0), (4.0, 0.0, 0.0), (0.0, 0.0, -4.0), material=1)
    emitter = _emitter(double_sided)
    if textured:
        emitter.emissive_texture = TextureRef(0)
    floor_mat = Material(name="floor", base_color=(0.8, 0.8, 0.8, 1.0), metallic=0.0,
                         roughness=1.0, alpha_mode=alpha_mode)
    # The camera stays below the light's plane, so it sees the light's lower face or none.
    cam = Camera(to_world=reference_scenes.look_at((0.0, min(0.8, 0.5 * height), 3.0), (0, 0, 0)),
                 yfov=math.radians(40.0))
    scene = reference_scenes.scene_of([light, floor], [emitter, floor_mat], cam)
    scene.textures = [_stripes()] if textured else []
    return scene


@pytest.mark.parametrize("alpha_mode,textured", [
    (AlphaMode.OPAQUE, False), (AlphaMode.BLEND, False), (AlphaMode.OPAQUE, True),
], ids=["path", "volpath", "path-textured"])
@pytest.mark.parametrize("half,height", [(0.3, 1.0), (2.0, 0.5)],
                         ids=["small-far-nee", "large-near-bsdf"])
def test_back_face_lights_like_front(half, height, alpha_mode, textured):
    """Double-sided, facing away = one-sided area, facing towards: the light-sampling pdf and
    the MIS weights of BSDF-sampled hits on the back face are right (a wrong pdf_direction
    biases the MIS sum; the two sizes tilt MIS towards NEE and towards BSDF sampling). The
    textured case compares area sampling (two_sided_area) with area's texel sampling."""
    k = 16
    ref = render_reference(_floor_scene(False, True, half, height, alpha_mode, textured),
                           RenderSettings(24, 24, spp=64, max_bounces=1, seed=5), replicates=k)
    two = render_reference(_floor_scene(True, False, half, height, alpha_mode, textured),
                           RenderSettings(24, 24, spp=64, max_bounces=1, seed=105), replicates=k)
    assert ref.mean[12, :, 0].mean() > 0.02  # the middle row: the floor under the light, lit
    verdict = compare_images(two.images, ref.images, ALPHA)
    assert verdict.p_value > ALPHA, verdict.summary()


# ---------------------------------------------------------------------- Vulkan vs Mitsuba


@pytest.fixture(scope="module")
def vk_context():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


def _scene_alpha() -> float:
    return scene_alpha(SUITE_ALPHA, len(corpus()))


def test_corpus_scene_validates(vk_context):
    report = validate_scene(SCENE, _scene_alpha(), ValidateOptions(), vk_context)
    assert report.passed, report.failures


def test_one_sided_reference_is_caught(vk_context, monkeypatch):
    """The old mapping (stock one-sided ``area`` for every emitter) blackens the back of the
    double-sided panel on the Mitsuba side only: the same check must fail."""
    monkeypatch.setattr(exporter, "emitter_plugin", lambda mat: "area")
    report = validate_scene(SCENE, _scene_alpha(), ValidateOptions(use_cache=False), vk_context)
    assert not report.passed
    assert any(f.startswith("bias") for f in report.failures)
