"""`vpt calibrate`'s engine: the image verdict run A/A — a renderer against itself with disjoint
master seeds — so that its stated false-alarm level is measured, not assumed.

Per scene and renderer, ``pairs`` A/A comparisons at the scene's validate budget (times
``scale``): each gives the scene-level p-value (which must be uniform on [0, 1]), every tile's
and a sample of pixels' p-values (the tails that the family corrections rely on), and a false
alarm when the scene p-value is at or below the scene's level. Master seeds: pair i uses
``base + 2i`` and ``base + 2i + 1``; with the renderers' seed strides (7919, 1000003) the
replicate seeds of distinct masters never meet for K < 7919.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from oracle.stats.image_test import compare_images
from oracle.verdicts.validate import (
    ValidateOptions,
    mitsuba_replicates,
    plan_scene,
    scene_alpha,
    vulkan_replicates,
)

BASE_SEED = 100_000
PIXEL_SAMPLE = 256  # pixel p-values kept per comparison (a fixed random subset)
HISTOGRAM_BINS = 10


def clopper_pearson(failures: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Exact two-sided binomial confidence interval of a rate."""
    if n == 0:
        return (0.0, 1.0)
    a = 1.0 - level
    low = 0.0 if failures == 0 else float(stats.beta.ppf(a / 2, failures, n - failures + 1))
    high = 1.0 if failures == n else float(stats.beta.ppf(1 - a / 2, failures + 1, n - failures))
    return (low, high)


@dataclass
class Calibration:
    scene: str
    renderer: str  # "vulkan" or "mitsuba"
    alpha: float  # the scene's level the false alarms are counted at
    scene_p: list[float] = field(default_factory=list)  # the family p-value of each run
    level_p: dict[str, list[float]] = field(default_factory=dict)  # each level's family p
    image_p: list[float] = field(default_factory=list)  # raw per-channel p of the image level
    tile_p: list[float] = field(default_factory=list)  # raw p of every noisy tile
    pixel_p: list[float] = field(default_factory=list)  # raw p of a sample of noisy pixels

    @property
    def false_alarms(self) -> int:
        return sum(p <= self.alpha for p in self.scene_p)

    def to_json(self) -> dict[str, Any]:
        n = len(self.scene_p)
        out: dict[str, Any] = {
            "scene": self.scene,
            "renderer": self.renderer,
            "pairs": n,
            "alpha": self.alpha,
            "false_alarms": self.false_alarms,
            "false_alarm_rate": self.false_alarms / n if n else None,
            "false_alarm_ci95": clopper_pearson(self.false_alarms, n),
            "scene_p": self.scene_p,
            "level_p": self.level_p,
        }
        # Raw p-values of valid tests must be uniform; family p-values (Šidák / BH over
        # positively dependent tests) may be conservative, never anti-conservative.
        for name, values in (("image", self.image_p), ("tile", self.tile_p),
                             ("pixel", self.pixel_p)):
            out[f"{name}_uniformity"] = uniformity(values, "two-sided")
        out["scene_uniformity"] = uniformity(self.scene_p, "greater")
        for lv, values in self.level_p.items():
            out[f"{lv}_family_uniformity"] = uniformity(values, "greater")
        return out


def uniformity(p_values: list[float], alternative: str) -> dict[str, Any]:
    """Histogram, KS test against U(0, 1) (``greater``: only an excess of small p-values
    rejects), and the observed tail rates with their intervals."""
    p = np.asarray(p_values, dtype=np.float64)
    if p.size == 0:
        return {"n": 0, "ks_p": 1.0}
    hist = np.histogram(p, bins=HISTOGRAM_BINS, range=(0.0, 1.0))[0]
    tails = {}
    for t in (0.05, 0.01, 0.001):
        k = int((p <= t).sum())
        tails[str(t)] = {"observed": k / p.size, "ci95": clopper_pearson(k, p.size)}
    return {"n": int(p.size), "histogram": hist.tolist(), "alternative": alternative,
            "ks_p": float(stats.kstest(p, "uniform", alternative=alternative).pvalue),
            "tails": tails}


def calibrate_scene(path: Path, renderer: str, pairs: int, opts: ValidateOptions, context: Any,
                    n_scenes: int, progress: Callable[[str], None] | None = None) -> Calibration:
    say = progress or (lambda _m: None)
    plan = plan_scene(path, opts, context)  # the same budget and weights as validate
    cal = Calibration(plan.name, renderer, scene_alpha(opts.alpha, n_scenes),
                      level_p={lv: [] for lv in ("image", "tile", "pixel")})
    rng = np.random.default_rng(0)

    def run(master: int) -> np.ndarray:
        if renderer == "vulkan":
            return vulkan_replicates(plan.scene, replace(plan.vulkan, seed=master),
                                     plan.budget.replicates, opts, context).images
        return mitsuba_replicates(plan.scene, replace(plan.mitsuba, seed=master),
                                  plan.budget.reference_replicates, opts).images

    for i in range(pairs):
        m = BASE_SEED + opts.master_seed * 10_000 + 2 * i
        v = compare_images(run(m), run(m + 1), cal.alpha, plan.weights)
        cal.scene_p.append(v.p_value)
        for lv in v.levels:
            cal.level_p[lv.level].append(lv.p_value)
        cal.image_p.extend(np.asarray(v.image_p).tolist())
        cal.tile_p.extend(np.asarray(v.tile_p)[np.asarray(v.tile_noisy)].tolist())
        raw = v.pixel_p[v.pixel_noisy]  # a fixed random subset of the noisy pixels' raw p
        cal.pixel_p.extend(raw[rng.choice(raw.size, min(PIXEL_SAMPLE, raw.size), False)].tolist())
        say(f"{plan.name} {renderer} A/A {i + 1}/{pairs}: p = {v.p_value:.3g}")
    return cal
