"""Independent replicates of a Vulkan render: K renders with distinct seeds, as the statistics
core's ReplicateResult (mean, variance of the mean, per-replicate counts and times)."""

from __future__ import annotations

from dataclasses import asdict, replace

import numpy as np
from tqdm import tqdm

from oracle.stats.replicates import ReplicateResult, replicate_seeds
from scenes.model import Scene
from scenes.settings import RenderSettings
from vulkan_pt.renderer import PassOptions, Renderer, RenderStats


def render_replicates(
    scene: Scene,
    settings: RenderSettings,
    replicates: int,
    options: PassOptions | None = None,
    context=None,
    keep_images: bool = False,
    progress: bool = False,
) -> ReplicateResult:
    """``info["stats"]`` holds the pass's counters summed over the replicates (rays, paths,
    NaN / Inf / negative samples as counted in the shader)."""
    if replicates < 2:
        raise ValueError("a variance needs at least 2 replicates")
    # Replicates are read for radiance only: no aux albedo / normal writes.
    options = replace(options or PassOptions(max_clamp=0.0), aux=False)
    seeds = replicate_seeds(settings.seed, replicates, "vulkan")
    renderer = Renderer(scene, replace(settings, seed=seeds[0]), options, context=context)
    images, seconds, total = [], [], RenderStats()
    for seed in tqdm(seeds, desc="replicates", disable=not progress, leave=False):
        renderer.apply_settings(replace(settings, seed=seed))  # a new seed resets
        stats = renderer.render(settings.spp)
        assert renderer.sample_count == settings.spp
        images.append(renderer.accumulation().astype(np.float64))
        seconds.append(stats.seconds)
        total.add(asdict(stats))
    return ReplicateResult.from_images(
        "vulkan", images, seeds, settings.spp, seconds,
        info={"stats": total.to_json()}, keep_images=keep_images,
    )
