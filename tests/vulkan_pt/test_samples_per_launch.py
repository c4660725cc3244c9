"""Several samples per ray-generation launch: sample s of a launch draws the random numbers of
its own frame and updates the running means with the same float operations, so on lavapipe the
accumulation, the aux images and the counters are bit-identical for any samples_per_launch,
including one that does not divide the frames; absurd values are refused."""

from __future__ import annotations

import shutil
from dataclasses import replace

import numpy as np
import pytest

from scenes import load_scene
from tests.helpers.paths import SCENES
from tests.helpers.vulkan import small_settings
from vulkan_pt import _core
from vulkan_pt.renderer import PassOptions, Renderer
from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR

FRAMES = 7
COUNTERS = ("frames", "rays", "paths", "nan_samples", "inf_samples", "negative_samples")


def render_with(r: Renderer, k: int | None, chunks: tuple[int, ...]) -> dict:
    """The raw images and summed counters after a reset and render(n) for n in chunks, with
    samples_per_launch k, from the same frame seed every time."""
    r.apply_settings(r.settings, replace(r.options, samples_per_launch=k))
    assert r.samples_per_launch == (1 if k is None else k)
    r.reset()
    r.frame_seed = 12345
    totals = dict.fromkeys(COUNTERS, 0)
    for n in chunks:
        d = r.raw.render(n)
        for key in COUNTERS:
            totals[key] += int(d[key])
    return {
        "accumulation": r.raw.read_accumulation(),  # alpha: the invalid-sample counts
        "albedo": r.raw.read_albedo(),
        "normal": r.raw.read_normal(),
        **totals,
    }


def assert_identical(a: dict, b: dict) -> None:
    for key in ("accumulation", "albedo", "normal"):
        assert a[key].dtype == np.float32
        assert np.array_equal(a[key], b[key]), key
    for key in COUNTERS:
        assert a[key] == b[key], key


@pytest.mark.parametrize("scene_name", ["cornell", "env_glossy"])
def test_images_and_counters_are_identical_for_any_samples_per_launch(vk_context, scene_name):
    scene, manifest = load_scene(SCENES / f"{scene_name}.json")
    r = Renderer(scene, small_settings(manifest, 32, 32), PassOptions(), context=vk_context)
    base = render_with(r, 1, (FRAMES,))
    assert base["paths"] == FRAMES * 32 * 32 and base["rays"] > base["paths"]
    for k in (3, 7):  # 3 does not divide 7: launches of 3, 3 and the remainder 1
        assert_identical(base, render_with(r, k, (FRAMES,)))
    # Split over calls (the second starts mid-accumulation), K larger than a call's frames.
    assert_identical(base, render_with(r, 4, (2, 5)))
    assert_identical(base, render_with(r, 16, (FRAMES,)))
    assert_identical(base, render_with(r, None, (FRAMES,)))  # lavapipe's default: 1


def test_pcg_sampler_and_per_frame_mode_are_identical_too(vk_context, cornell):
    scene, manifest = cornell
    opts = PassOptions(sampler="pcg", accumulate=False)
    r = Renderer(scene, small_settings(manifest, 16, 16), opts, context=vk_context)
    base = render_with(r, 1, (FRAMES,))
    for k in (2, 7):  # per-frame mode: the image is the last frame's sample either way
        assert_identical(base, render_with(r, k, (FRAMES,)))


def test_invalid_sample_counters_are_identical(tmp_path, vk_context, cornell):
    """A mutant closest-hit emitting NaN, Inf and negative radiance in three columns: the
    counters and the per-pixel invalid counts do not depend on the samples per launch."""
    anchor = "  path.radiance += direct;\n"
    shaders = tmp_path / "shaders"
    shutil.copytree(DEFAULT_SHADER_DIR, shaders)
    chit = shaders / "closesthit.rchit"
    src = chit.read_text()
    assert src.count(anchor) == 1
    chit.write_text(src.replace(anchor, anchor + (
        "  if (depth == 0u && gl_LaunchIDEXT.x == 3u) path.radiance = vec3(0.0) / 0.0;\n"
        "  if (depth == 0u && gl_LaunchIDEXT.x == 5u) path.radiance = vec3(1e38) * 1e38;\n"
        "  if (depth == 0u && gl_LaunchIDEXT.x == 7u) path.radiance = vec3(-1.0);\n")))
    scene, manifest = cornell
    opts = PassOptions(shader_dir=shaders, max_clamp=0.0)
    r = Renderer(scene, small_settings(manifest, 16, 16), opts, context=vk_context)
    base = render_with(r, 1, (FRAMES,))
    assert base["nan_samples"] == base["inf_samples"] == FRAMES * 16
    assert base["negative_samples"] >= FRAMES * 16
    assert (base["accumulation"][:, 3, 3] == FRAMES).all()
    assert_identical(base, render_with(r, 3, (FRAMES,)))


def test_alpha_scenes_keep_one_sample_per_launch(vk_context):
    """The any-hit's coin hashes pc.frame_seed, which a launch's later samples would share."""
    scene, manifest = load_scene(SCENES / "alpha.json")
    r = Renderer(scene, small_settings(manifest, 16, 16), PassOptions(samples_per_launch=5),
                 context=vk_context)
    assert r.samples_per_launch == 1
    assert r.raw.samples_per_launch == 5  # the setting stays; the scene overrides it


def test_default_rule():
    assert _core.default_samples_per_launch(True, 512, 512) == 1  # CPU device: as before
    assert _core.default_samples_per_launch(False, 512, 512) == 4  # >= 2^20 paths a launch
    assert _core.default_samples_per_launch(False, 1000, 1000) == 2
    assert _core.default_samples_per_launch(False, 2048, 2048) == 1
    assert _core.default_samples_per_launch(False, 8, 8) == 256  # capped


@pytest.mark.parametrize("k", [0, -1, _core.MAX_SAMPLES_PER_LAUNCH + 1, 2.5, True, "4"])
def test_absurd_samples_per_launch_is_refused(vk_context, cornell, k):
    scene, manifest = cornell
    with pytest.raises(ValueError, match="samples_per_launch"):
        Renderer(scene, small_settings(manifest, 8, 8), PassOptions(samples_per_launch=k),
                 context=vk_context)


def test_the_pass_refuses_zero_itself(vk_context, cornell):
    scene, manifest = cornell
    r = Renderer(scene, small_settings(manifest, 8, 8), PassOptions(), context=vk_context)
    for k in (0, _core.MAX_SAMPLES_PER_LAUNCH + 1):
        with pytest.raises(ValueError, match=r"samples_per_launch must be within 1\.\."):
            r.raw.samples_per_launch = k
    r.raw.samples_per_launch = _core.MAX_SAMPLES_PER_LAUNCH
    assert r.samples_per_launch == _core.MAX_SAMPLES_PER_LAUNCH
