"""Independent replicates of a Vulkan render: K renders with distinct seeds, as the statistics
core's ReplicateResult (mean, variance of the mean, per-replicate counts and times)."""

from __future__ import annotations

from dataclasses import asdict, replace

import numpy as np
from tqdm import tqdm

from engines.replicates import ReplicateResult, replicate_seeds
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
    first: int = 0,
    renderer: Renderer | None = None,
) -> ReplicateResult:
    """Replicates ``first`` .. ``first + replicates - 1``: a batch of a sequential test draws the
    seeds and frame seeds a single run would (replicate k starts at frame seed k * spp, as in
    one pass rendering replicates 0 .. k in turn), so its images are that run's bit for bit.
    ``info["stats"]`` holds the pass's counters summed over the
    replicates (rays, paths, ...); ``invalid_samples`` the NaN / Inf / negative samples the
    shader counted. ``renderer``: reuse this one (same scene) instead of building a pass: its
    frame seed is set as above, so the images are a new pass's bit for bit, and lavapipe
    compiles a new shader directory's pipeline once instead of once per call."""
    if replicates < 2:
        raise ValueError("a variance needs at least 2 replicates")
    # Replicates are read for radiance only: no aux albedo / normal writes.
    options = replace(options or PassOptions(max_clamp=0.0), aux=False)
    seeds = replicate_seeds(settings.seed, first + replicates, "vulkan")[first:]
    if renderer is None:
        renderer = Renderer(scene, replace(settings, seed=seeds[0]), options, context=context)
    else:
        if renderer.scene is not scene:
            raise ValueError("render_replicates: the renderer was built for another scene")
        renderer.apply_settings(replace(settings, seed=seeds[0]), options)
    # Where one new pass rendering replicates 0 .. first - 1 in turn would be.
    renderer.frame_seed = (first * settings.spp) % (1 << 32)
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
        invalid_samples=total.invalid_samples,
    )
