"""The pass renders on lavapipe: finite, non-negative, not constant; the validation layer is
clean; the pipeline is the seed's (SBT 1/2/1, recursion depth 2)."""

from __future__ import annotations

import numpy as np

from tests.vulkan_pt.conftest import small_settings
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
    from tests.vulkan_pt.conftest import SCENES
    from vulkan_pt import _core
    from vulkan_pt.scene import load_scene

    ctx = _core.Context("lavapipe", True)
    assert ctx.validation_enabled
    for name in ("alpha", "default"):  # any-hit + textures + env NEE + lights between them
        scene, manifest = load_scene(SCENES / f"{name}.json")
        r = Renderer(scene, small_settings(manifest, 16, 16), PassOptions(), context=ctx)
        r.render(2)
        r.accumulation()
    assert ctx.validation_errors == 0, "\n".join(ctx.validation_messages)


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
