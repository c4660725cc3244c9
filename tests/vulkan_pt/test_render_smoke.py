"""The pass renders on lavapipe: finite, non-negative, not constant; the validation layer is
clean; the pipeline is the seed's (SBT 1/2/1, recursion depth 2)."""

from __future__ import annotations

import numpy as np

from tests.helpers.vulkan import small_settings
from vulkan_pt.renderer import PassOptions, Renderer


def test_smoke_render_is_finite_nonnegative_and_not_constant(vk_context, default_scene):
    scene, manifest = default_scene
    r = Renderer(scene, small_settings(manifest), PassOptions(), context=vk_context)
    stats = r.render(4)
    img = r.accumulation()
    assert img.shape == (32, 32, 3) and img.dtype == np.float32
    assert np.isfinite(img).all()
    assert (img >= 0).all()
    assert img.std() > 1e-3  # not constant
    assert stats.paths == 4 * 32 * 32
    assert stats.rays >= stats.paths
    assert stats.nan_samples == stats.inf_samples == stats.negative_samples == 0
    assert r.invalid_sample_counts().sum() == 0


def test_validation_layer_reports_no_errors():
    """One full render under VK_LAYER_KHRONOS_validation: its messenger counts zero errors."""
    from scenes import load_scene
    from tests.helpers.paths import SCENES
    from vulkan_pt import _core

    ctx = _core.Context("lavapipe", True)
    assert ctx.validation_enabled
    for name in ("alpha", "default"):  # any-hit + textures + env NEE + lights between them
        scene, manifest = load_scene(SCENES / f"{name}.json")
        r = Renderer(scene, small_settings(manifest, 16, 16), PassOptions(), context=ctx)
        r.render(2)
        r.accumulation()
    assert ctx.validation_errors == 0, "\n".join(ctx.validation_messages)
    assert ctx.validation_warnings == 0, "\n".join(ctx.validation_messages)


def test_pipeline_layout_matches_the_seed(vk_context, cornell, default_scene):
    scene, manifest = default_scene
    r = Renderer(scene, small_settings(manifest, 8, 8), PassOptions(), context=vk_context)
    r.render(1)
    info = r.pipeline_info()
    sbt = info["sbt_regions"]
    stride = sbt["raygen"]["stride"]
    assert sbt["raygen"]["size"] == stride  # raygen region size must equal its stride
    assert sbt["miss"]["size"] == 2 * stride  # environment + shadow miss
    assert sbt["hit"]["size"] == stride  # one hit group
    assert info["recursion_depth"] == 2  # raygen -> closest-hit -> shadow ray
    assert info["recursion_depth"] <= info["device_max_recursion_depth"]
    assert info["stages"][:4] == ["raygen", "miss", "shadow_miss", "closesthit"]


def test_features_leave_out_what_the_scene_does_not_need(vk_context, cornell, default_scene):
    scene, manifest = cornell  # opaque, no textures, no env, one directional light
    r = Renderer(scene, small_settings(manifest, 8, 8), PassOptions(), context=vk_context)
    r.render(1)
    f = r.pipeline_info()["features"]
    assert f == {
        "HAS_ENV": False,
        "ENV_NEE": False,
        "HAS_LIGHTS": True,
        "HAS_TEXTURES": False,
        "HAS_ALPHA": False,
        "USE_PCG": False,
        "WRITE_AUX": True,
        "HAS_NORMAL_TEXTURES": False,
        "HAS_EMISSIVE_TEXTURES": False,
    }
    assert "anyhit" not in r.pipeline_info()["stages"]  # no any-hit stage in opaque scenes
    scene, manifest = default_scene
    r = Renderer(
        scene, small_settings(manifest, 8, 8), PassOptions(sampler="pcg"), context=vk_context
    )
    r.render(1)
    f = r.pipeline_info()["features"]
    assert f["HAS_ENV"] and f["ENV_NEE"] and f["HAS_TEXTURES"] and f["USE_PCG"]
    assert not f["HAS_LIGHTS"]  # directional lights default off while env sampling is on


def test_denoiser_round_trip_through_the_render_target_set(vk_context, default_scene):
    """The async OIDN denoiser reads back the accumulation and aux buffers, filters on a worker
    thread and uploads into set 2; the raw accumulation is left untouched."""
    from vulkan_pt.denoise import Denoiser

    scene, manifest = default_scene
    r = Renderer(scene, small_settings(manifest, 32, 32), PassOptions(), context=vk_context)
    r.render(4)
    raw = r.accumulation()
    d = Denoiser(readback=lambda: (r.accumulation(), r.albedo(), r.normal()),
                 upload=r.upload_denoised)
    assert d.request()
    d.wait()
    out = r.denoised()
    assert np.isfinite(out).all() and out.shape == raw.shape
    np.testing.assert_array_equal(out, d.result)
    np.testing.assert_array_equal(r.accumulation(), raw)
    assert np.abs(out - raw).mean() > 0  # it did filter
