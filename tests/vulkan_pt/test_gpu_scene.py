"""The GpuScene owns the scene's GPU resources apart from the pass: it builds the env alias table
itself from the sampling weights (nothing comes back to Python), refuses late uploads, and the
pass it is given keeps it alive."""

from __future__ import annotations

import gc

import numpy as np
import pytest

from tests.helpers.vulkan import small_settings
from vulkan_pt import gpu_scene
from vulkan_pt.renderer import Renderer


def test_the_alias_table_is_built_from_the_weights(vk_context, default_scene):
    scene, manifest = default_scene
    r = Renderer(scene, small_settings(manifest, 8, 8), context=vk_context)
    weights = gpu_scene.env_sampling_weights(scene.env)
    assert r.env_weight_total == pytest.approx(weights.sum(), rel=1e-12)
    r.render(1)  # the pipeline exists from the first frame on
    assert r.pipeline_info()["features"]["ENV_NEE"]


def test_an_all_zero_map_leaves_env_nee_off(vk_context):
    from vulkan_pt import _core

    g = _core.GpuScene(vk_context)
    g.set_materials(gpu_scene.pack_materials([]))
    g.set_environment(np.zeros((4, 8, 3), dtype=np.float32), np.zeros(32))
    g.build()
    assert g.env_weight_total == 0.0


def test_bad_environment_and_late_uploads_are_refused(vk_context):
    from vulkan_pt import _core

    g = _core.GpuScene(vk_context)
    with pytest.raises(ValueError, match="one sampling weight per"):
        g.set_environment(np.ones((4, 8, 3), dtype=np.float32), np.ones(31))
    with pytest.raises(ValueError, match="negative or not finite"):
        g.set_environment(np.ones((1, 2, 3), dtype=np.float32), np.array([1.0, -1.0]))
    g.set_materials(gpu_scene.pack_materials([]))
    g.build()
    with pytest.raises(RuntimeError, match="after build"):
        g.set_materials(gpu_scene.pack_materials([]))


def test_the_pass_needs_a_built_scene(vk_context):
    from vulkan_pt import _core

    g = _core.GpuScene(vk_context)
    with pytest.raises(RuntimeError, match="built GpuScene"):
        _core.ReferenceViewPass(g, b"", b"", b"", b"", b"", np.zeros(4096, dtype=np.uint32),
                                np.zeros(16384, dtype=np.uint32))


def test_the_pass_keeps_its_scene_alive(vk_context, cornell):
    scene, manifest = cornell
    r = Renderer(scene, small_settings(manifest, 8, 8), context=vk_context)
    del r.device_scene
    gc.collect()
    r.render(2)
    assert np.isfinite(r.accumulation()).all()


def test_env_sampling_weights_follow_the_numpy_rule():
    """The C++ weights (two streaming passes) against the rule written with numpy: luminance,
    3 x 3 max (columns periodic, rows clamped), times sin(theta)."""
    from scenes.model import EnvMap

    rng = np.random.default_rng(7)
    for h, w in ((2, 2), (3, 5), (17, 40), (1025, 1024)):  # the last on two threads
        px = (rng.random((h, w, 3)) - 0.2).astype(np.float32)  # negative texels clip to 0
        lum = np.maximum(px.astype(np.float64) @ gpu_scene.LUMINANCE, 0.0)
        cols = np.maximum(np.maximum(np.roll(lum, 1, axis=1), lum), np.roll(lum, -1, axis=1))
        rows = np.pad(cols, ((1, 1), (0, 0)), mode="edge")
        fp = np.maximum(np.maximum(rows[:-2], rows[1:-1]), rows[2:])
        want = fp * np.sin(np.pi * (np.arange(h) + 0.5) / h)[:, None]
        got = gpu_scene.env_sampling_weights(EnvMap(px))
        np.testing.assert_allclose(got, want.reshape(-1), rtol=1e-15, atol=0)
