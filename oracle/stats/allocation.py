"""Budgets from a power target: how many samples each side of a two-sample test needs for a
stated detectable bias, in the least time (Neyman allocation with costs).

With per-sample standard deviations s_a, s_b of the tested statistic (relative to its value)
and costs c_a, c_b per sample, the variance of the difference of means is
s_a^2 / N_a + s_b^2 / N_b. Holding it at V = (target / t_crit)^2 at least total cost
c_a N_a + c_b N_b puts N ∝ s / sqrt(c) on each side (Lagrange), which costs
(s_a sqrt(c_a) + s_b sqrt(c_b))^2 / V.

Costs are *nominal*: samples x pixels x a fixed per-renderer cost per sample, never a timing of
this run, so a budget (and with it the verdict) is the same on a busy machine as on a quiet one.
Samples per replicate are rounded up to coarse steps (1, 2, 3, 4, 6, 8, 12, ...): a budget then
moves only when the noise moves by a step, and the cached references stay valid.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from scipy import stats

# Seconds per sample per pixel on the 2-core reference machine: the medians over the CI corpus
# of docs/figures/validate.json (Vulkan on lavapipe; Mitsuba's LLVM variant, as rendered).
SAMPLE_COST = {"vulkan": 0.55e-6, "mitsuba": 0.17e-6}


def spp_steps(limit: int = 1 << 20) -> list[int]:
    """1, 2, 3, 4, 6, 8, 12, 16, ...: powers of two and 1.5 times them."""
    out, p = [1], 2
    while p <= limit:
        out.extend(x for x in (p, 3 * p // 2) if x <= limit)
        p *= 2
    return sorted(set(out))


def step_up(x: float) -> int:
    """The smallest step at or above x (the largest step, 2^20, past it: the cap then binds)."""
    steps = spp_steps()
    return next((s for s in steps if s >= x - 1e-9), steps[-1])


def step_down(x: float) -> int:
    return max([s for s in spp_steps() if s <= x + 1e-9] or [1])


@dataclass
class Allocation:
    """One scene's sized budget: spp per replicate per side and what it predicts."""

    spp: tuple[int, int]  # (test side a, reference side b)
    target_rel_mdb: float
    predicted_rel_mdb: float
    nominal_seconds: float  # by SAMPLE_COST, both sides, all replicates
    cap_seconds: float
    capped: bool  # the cap, not the target, set the budget
    rel_sd_per_sample: tuple[float, float]  # s_a, s_b of the channel sized for
    channel: int

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["spp"] = list(self.spp)
        d["rel_sd_per_sample"] = list(self.rel_sd_per_sample)
        return d


def predicted_rel_mdb(s: tuple[float, float], k: tuple[int, int], spp: tuple[int, int],
                      per_test_level: float) -> float:
    """t_crit(Welch dof) x se of the difference of K-replicate means, relative (50 % power)."""
    v = [si**2 / (ki * sppi) for si, ki, sppi in zip(s, k, spp, strict=True)]
    denom = sum(vi**2 / (ki - 1) for vi, ki in zip(v, k, strict=True))
    dof = max(sum(v) ** 2 / denom if denom > 0 else math.inf, min(k) - 1)
    return float(stats.t.isf(0.5 * per_test_level, dof)) * math.sqrt(sum(v))


def allocate(rel_sd: list[tuple[float, float]], k: tuple[int, int], pixels: int,
             target_rel_mdb: float, per_test_level: float, cap_seconds: float,
             costs: tuple[float, float] = (SAMPLE_COST["vulkan"], SAMPLE_COST["mitsuba"]),
             ) -> Allocation:
    """``rel_sd``: per channel, each side's per-sample standard deviation of the statistic
    relative to its value (a replicate of spp samples has sd s / sqrt(spp)); the cheapest
    channel to bring to the target is sized (the published detectable bias is the best
    channel's). ``k``: replicates per side (fixed: the looks of the sequential test are
    fractions of them)."""
    options: list[Allocation] = []
    for c, s in enumerate(rel_sd):
        if not all(math.isfinite(x) and x > 0 for x in s):
            continue
        cost = [ci * pixels for ci in costs]
        t = float(stats.t.isf(0.5 * per_test_level, sum(k) - 2))
        for _ in range(3):  # t at the allocation's Welch dof (a fixed point in a few steps)
            var = (target_rel_mdb / t) ** 2
            lam = sum(si * math.sqrt(ci) for si, ci in zip(s, cost, strict=True))
            spp = tuple(step_up(si * lam / (var * math.sqrt(ci)) / ki)
                        for si, ci, ki in zip(s, cost, k, strict=True))
            mdb = predicted_rel_mdb(s, k, spp, per_test_level)
            t = t * target_rel_mdb / mdb if mdb > target_rel_mdb else t
            if mdb <= target_rel_mdb:
                break
        seconds = sum(ki * sppi * ci for ki, sppi, ci in zip(k, spp, cost, strict=True))
        capped = seconds > cap_seconds
        if capped:  # the same split, scaled into the cap
            f = cap_seconds / seconds
            spp = tuple(step_down(sppi * f) for sppi in spp)
            seconds = sum(ki * sppi * ci for ki, sppi, ci in zip(k, spp, cost, strict=True))
            mdb = predicted_rel_mdb(s, k, spp, per_test_level)
        options.append(Allocation((int(spp[0]), int(spp[1])), target_rel_mdb, mdb, seconds,
                                  cap_seconds, capped, (float(s[0]), float(s[1])), c))
    if not options:
        raise ValueError("no channel with noise on both sides: nothing to size")
    # the cheapest channel that meets the target; if none does (capped), the most sensitive
    return min(options, key=lambda a: (a.predicted_rel_mdb > target_rel_mdb,
                                       a.nominal_seconds if a.predicted_rel_mdb <= target_rel_mdb
                                       else a.predicted_rel_mdb))
