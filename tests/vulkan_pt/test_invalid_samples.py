"""NaN, Inf and negative samples are counted in the shader and reported, never silently
dropped: a mutant closest-hit that emits them must show up in the counters and per pixel."""

from __future__ import annotations

import shutil

import numpy as np

from tests.helpers.vulkan import small_settings
from vulkan_pt.renderer import PassOptions, Renderer
from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR

ANCHOR = "  path.radiance += direct;\n"


def mutant_dir(tmp_path, injected: str):
    d = tmp_path / "shaders"
    shutil.copytree(DEFAULT_SHADER_DIR, d)
    chit = d / "closesthit.rchit"
    src = chit.read_text()
    assert src.count(ANCHOR) == 1
    chit.write_text(src.replace(ANCHOR, ANCHOR + injected))
    return d


def test_nan_inf_negative_samples_are_counted(tmp_path, vk_context, cornell):
    scene, manifest = cornell
    injected = (
        "  if (depth == 0u && gl_LaunchIDEXT.x == 3u) path.radiance = vec3(0.0) / 0.0;\n"
        "  if (depth == 0u && gl_LaunchIDEXT.x == 5u) path.radiance = vec3(1e38) * 1e38;\n"
        "  if (depth == 0u && gl_LaunchIDEXT.x == 7u) path.radiance = vec3(-1.0);\n"
    )
    opts = PassOptions(shader_dir=mutant_dir(tmp_path, injected), max_clamp=0.0)
    r = Renderer(scene, small_settings(manifest, 16, 16), opts, context=vk_context)
    stats = r.render(4)
    hit_rows = 16  # the cornell box fills the view, so every primary ray hits a surface
    assert stats.nan_samples == 4 * hit_rows
    assert stats.inf_samples == 4 * hit_rows
    assert stats.negative_samples >= 4 * hit_rows
    invalid = r.invalid_sample_counts()
    assert (invalid[:, 3] == 4).all() and (invalid[:, 5] == 4).all()
    assert invalid[:, [0, 1, 2, 4, 6]].sum() == 0
    img = r.accumulation()
    assert np.isfinite(img).all()  # invalid samples contribute zero to the mean...
    assert (img[:, 7] < 0).any()  # ...negative ones are kept, so a bug stays visible


def test_clean_shaders_count_nothing(vk_context, cornell):
    scene, manifest = cornell
    r = Renderer(
        scene, small_settings(manifest, 16, 16), PassOptions(max_clamp=0.0), context=vk_context
    )
    stats = r.render(4)
    assert stats.nan_samples == stats.inf_samples == stats.negative_samples == 0


def test_replicates_carry_the_counts_as_typed_fields(tmp_path, vk_context, cornell):
    """ReplicateResult.invalid_samples sums the shader's counts over the replicates (the mutant
    above, 2 replicates of 4 spp), and a summary's JSON reads back into the same type."""
    from engines.replicates import InvalidSamples, ReplicateResult
    from vulkan_pt.replicates import render_replicates

    scene, manifest = cornell
    injected = "  if (depth == 0u && gl_LaunchIDEXT.x == 3u) path.radiance = vec3(0.0) / 0.0;\n"
    opts = PassOptions(shader_dir=mutant_dir(tmp_path, injected), max_clamp=0.0)
    res = render_replicates(scene, small_settings(manifest, 16, 16, spp=4), 2, opts,
                            context=vk_context)
    assert res.invalid_samples == InvalidSamples(nan=2 * 4 * 16, inf=0, negative=0)
    summary = res.summary()
    assert summary["invalid_samples"] == {"nan": 128, "inf": 0, "negative": 0}
    back = ReplicateResult(mean=res.mean, variance_of_mean=res.variance_of_mean,
                           **{k: v for k, v in summary.items() if k != "replicates"})
    assert back.invalid_samples == res.invalid_samples
