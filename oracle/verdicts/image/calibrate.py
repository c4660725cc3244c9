"""`vpt calibrate`'s verdict code: the image verdict run A/A — a renderer against itself with
disjoint master seeds — so that its stated false-alarm level is measured, not assumed.

Per scene and renderer, ``pairs`` A/A comparisons at the scene's validate budget (times
``scale``), each judged by the same sequential test `vpt validate` runs (the looks on prefixes
of the replicates, oracle.stats.sequential): a false alarm is a rejection at any look. Each pair
also gives the fixed-sample p-values of all its replicates — the scene's (which must be uniform
on [0, 1]), every tile's and a sample of pixels' (the tails the family corrections rely on).
Master seeds: pair i uses ``base + 2i`` and ``base + 2i + 1``; with the renderers' seed strides
(7919, 1000003) the replicate seeds of distinct masters never meet for K < 7919.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from oracle.stats.image_test import compare_images
from oracle.stats.sequential import sequential_compare
from oracle.verdicts.image.validate import ValidateOptions, plan_scene, replicate_sets, scene_alpha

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
    rejected: list[bool] = field(default_factory=list)  # the sequential verdict of each pair
    sequential_p: list[float] = field(default_factory=list)
    stopped_at: list[int] = field(default_factory=list)  # looks taken

    @property
    def false_alarms(self) -> int:
        return sum(self.rejected)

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
            "sequential_p": self.sequential_p,
            "rejected": self.rejected,
            "looks_taken": self.stopped_at,
            "fixed_sample_false_alarms": sum(p <= self.alpha for p in self.scene_p),
        }
        # Raw p-values of valid tests must be uniform; family p-values (Šidák / BH over
        # positively dependent tests) may be conservative, never anti-conservative.
        for name, values in (("image", self.image_p), ("tile", self.tile_p),
                             ("pixel", self.pixel_p)):
            out[f"{name}_uniformity"] = uniformity(values, "two-sided")
        out["scene_uniformity"] = uniformity(self.scene_p, "greater")
        out["sequential_uniformity"] = uniformity(self.sequential_p, "greater")
        for lv, values in self.level_p.items():
            out[f"{lv}_family_uniformity"] = uniformity(values, "greater")
        return out


def pairs_to_show(rate: float, false_alarms: int = 0, level: float = 0.95) -> int:
    """Battery runs needed for the upper end of the two-sided Clopper–Pearson interval to fall
    to ``rate`` when ``false_alarms`` of them raise one."""
    lo, hi = false_alarms, false_alarms + 1  # the upper end falls as n grows
    while clopper_pearson(false_alarms, hi, level)[1] > rate:
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if clopper_pearson(false_alarms, mid, level)[1] > rate else (lo, mid)
    return hi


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

    for i in range(pairs):
        m = BASE_SEED + opts.master_seed * 10_000 + 2 * i
        # both sides of the pair at once (on a cluster, side by side)
        a, b = (r.images for r in replicate_sets(plan, renderer, [m, m + 1], opts, context))
        seq = sequential_compare(a, b, cal.alpha, plan.weights)
        cal.rejected.append(not seq.passed)
        cal.sequential_p.append(seq.p_value)
        cal.stopped_at.append(len(seq.looks))
        # all replicates' fixed-sample p-values (the last look's, unless it stopped early)
        v = compare_images(a, b, cal.alpha, plan.weights) if seq.stopped_early else seq.verdict
        cal.scene_p.append(v.p_value)
        for lv in v.levels:
            cal.level_p[lv.level].append(lv.p_value)
        cal.image_p.extend(np.asarray(v.image_p).tolist())
        cal.tile_p.extend(np.asarray(v.tile_p)[np.asarray(v.tile_noisy)].tolist())
        raw = v.pixel_p[v.pixel_noisy]  # a fixed random subset of the noisy pixels' raw p
        cal.pixel_p.extend(raw[rng.choice(raw.size, min(PIXEL_SAMPLE, raw.size), False)].tolist())
        say(f"{plan.name} {renderer} A/A {i + 1}/{pairs}: p = {v.p_value:.3g}, sequential "
            f"{'rejects' if not seq.passed else 'passes'} (p = {seq.p_value:.3g})")
    return cal
