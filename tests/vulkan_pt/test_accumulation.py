"""Accumulation: the running average equals the float64 mean of the per-frame images; the reset
logic restarts on lighting changes and keeps accumulating otherwise."""

from __future__ import annotations

import shutil
from dataclasses import replace

import numpy as np

from scenes.model import Camera
from tests.helpers.vulkan import small_settings
from vulkan_pt.renderer import PassOptions, Renderer
from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR

FRAMES = 24


def running_mean_and_frame_mean(ctx, scene_and_manifest, shader_dir=None):
    """The running average after FRAMES frames and the float64 mean of the same frames, each
    rendered in per-frame mode (same seeds, same sample indices)."""
    scene, manifest = scene_and_manifest
    settings = small_settings(manifest, 24, 24)
    per_frame = Renderer(scene, settings, PassOptions(accumulate=False, shader_dir=shader_dir),
                         context=ctx)
    frames = []
    for _ in range(FRAMES):
        per_frame.render(1)
        frames.append(per_frame.accumulation().astype(np.float64))
    frames = np.stack(frames)
    assert np.ptp(frames, axis=0).max() > 0  # the frames really differ
    running = Renderer(scene, settings, PassOptions(shader_dir=shader_dir), context=ctx)
    running.render(FRAMES)
    assert running.sample_count == FRAMES
    return running.accumulation().astype(np.float64), frames.mean(axis=0)


def test_running_average_equals_float64_mean_of_frames(vk_context, default_scene):
    acc, mean = running_mean_and_frame_mean(vk_context, default_scene)
    # float32 running mean: relative error grows ~ n * eps; 24 frames -> well under 1e-5.
    np.testing.assert_allclose(acc, mean, rtol=2e-5, atol=1e-6)


def test_a_wrong_running_weight_is_caught(vk_context, default_scene, tmp_path):
    """Companion: mix(old, new, 1/n) instead of 1/(n+1) must fail the same comparison."""
    shaders = tmp_path / "shaders"
    shutil.copytree(DEFAULT_SHADER_DIR, shaders)
    rgen = shaders / "reference_view.rgen"
    src = rgen.read_text()
    assert src.count("float t = 1.0 / (n + 1.0);") == 1
    rgen.write_text(src.replace("float t = 1.0 / (n + 1.0);", "float t = 1.0 / n;"))
    acc, mean = running_mean_and_frame_mean(vk_context, default_scene, shaders)
    assert not np.allclose(acc, mean, rtol=2e-5, atol=1e-6)


def test_camera_change_resets_and_unchanged_frames_keep_accumulating(vk_context, cornell):
    scene, manifest = cornell
    r = Renderer(scene, small_settings(manifest, 16, 16), PassOptions(), context=vk_context)
    r.render(3)
    assert r.sample_count == 3
    r.render(2)
    assert r.sample_count == 5  # nothing changed: keeps accumulating
    moved = scene.camera.to_world.copy()
    moved[0, 3] += 0.05
    r.set_camera(Camera(moved, scene.camera.yfov, scene.camera.znear))
    r.render(1)
    assert r.sample_count == 1  # the camera moved: restarted
    r.render(1)
    assert r.sample_count == 2


def test_settings_and_light_changes_reset(vk_context, cornell):
    scene, manifest = cornell
    settings = small_settings(manifest, 16, 16)
    r = Renderer(scene, settings, PassOptions(), context=vk_context)
    r.render(2)
    r.apply_settings(settings)  # the same values again: no reset
    r.render(1)
    assert r.sample_count == 3
    r.apply_settings(replace(settings, max_bounces=settings.max_bounces + 1))
    r.render(1)
    assert r.sample_count == 1
    r.apply_settings(replace(settings, directional_lights=False))  # light set changes
    r.render(1)
    assert r.sample_count == 1
    r.set_environment_transform(30.0, 1.0)  # env rotation counts even without an env map
    r.render(1)
    assert r.sample_count == 1


def test_aux_writes_leave_the_radiance_bit_identical(vk_context, default_scene):
    """WRITE_AUX off (replicates, benchmarks) skips the albedo / normal images only."""
    scene, manifest = default_scene
    settings = small_settings(manifest, 24, 24)
    images = []
    for aux in (True, False):
        r = Renderer(scene, settings, PassOptions(aux=aux), context=vk_context)
        r.render(8)
        assert r.pipeline_info()["features"]["WRITE_AUX"] == aux
        images.append(r.accumulation())
        if aux:
            assert np.abs(r.albedo()).max() > 0
    np.testing.assert_array_equal(images[0], images[1])
