"""Independent replicates of a Vulkan render: K renders with distinct seeds, their mean and the
per-pixel variance of that mean. Variance comes from replicates only, never from the correlated
QMC samples inside one render."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import numpy as np
from tqdm import tqdm

from oracle.stats.replicates import replicate_moments
from scenes.model import Scene
from scenes.settings import RenderSettings
from vulkan_pt.renderer import PassOptions, Renderer, RenderStats

SEED_STRIDE = 7919  # replicate k of a request with seed s renders with seed s * 7919 + k


def replicate_seed(seed: int, k: int) -> int:
    return (seed * SEED_STRIDE + k) % (1 << 32)


@dataclass
class ReplicateResult:
    mean: np.ndarray  # (H, W, 3) float64
    variance_of_mean: np.ndarray  # (H, W, 3): sample variance of the replicates / K
    replicates: int
    spp: int  # per replicate
    seeds: list[int]
    seconds: list[float] = field(default_factory=list)
    stats: RenderStats = field(default_factory=RenderStats)
    images: np.ndarray | None = None  # (K, H, W, 3) when kept

    def to_json(self) -> dict:
        return {
            "replicates": self.replicates,
            "spp": self.spp,
            "seeds": self.seeds,
            "seconds": self.seconds,
            "stats": self.stats.to_json(),
        }


def render_replicates(
    scene: Scene,
    settings: RenderSettings,
    replicates: int,
    options: PassOptions | None = None,
    context=None,
    keep_images: bool = False,
    progress: bool = False,
) -> ReplicateResult:
    if replicates < 2:
        raise ValueError("a variance needs at least 2 replicates")
    options = options or PassOptions(max_clamp=0.0)
    seeds = [replicate_seed(settings.seed, k) for k in range(replicates)]
    renderer = Renderer(scene, replace(settings, seed=seeds[0]), options, context=context)
    images, seconds, total = [], [], RenderStats()
    for seed in tqdm(seeds, desc="replicates", disable=not progress, leave=False):
        renderer.apply_settings(replace(settings, seed=seed))  # a new seed resets
        stats = renderer.render(settings.spp)
        assert renderer.sample_count == settings.spp
        images.append(renderer.accumulation().astype(np.float64))
        seconds.append(stats.seconds)
        total.add(asdict(stats))
    stack = np.stack(images)
    mean, variance_of_mean = replicate_moments(stack)
    return ReplicateResult(
        mean=mean,
        variance_of_mean=variance_of_mean,
        replicates=replicates,
        spp=settings.spp,
        seeds=seeds,
        seconds=seconds,
        stats=total,
        images=stack if keep_images else None,
    )
