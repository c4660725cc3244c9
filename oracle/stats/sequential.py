"""The sequential image verdict: replicates arrive in batches, the three-level test of
oracle.stats.image_test looks at them after each batch, and a scene stops as soon as it fails.

Design (docs/validation.md, "Sequential verdict"): a group-sequential test with Lan–DeMets alpha
spending, O'Brien–Fleming type, ``spent(tau) = 2 - 2 Phi(z_{1 - alpha/2} / sqrt(tau))``, at
looks fixed in advance as fractions of each side's replicates (``LOOK_FRACTIONS``; the
information fraction tau is the fraction of replicates, never of time). Look j is rejected when
the full three-level p-value of the replicates so far is at or below the increment
``spent(tau_j) - spent(tau_{j-1})``. The increments sum to ``alpha``, so by the union bound the
probability of any false rejection is at most ``alpha`` whatever the dependence between looks
and whatever the per-look statistic, as long as each look's p-value is valid at its own sample
size: Welch's t with its own degrees of freedom at every look (no normal boundary, which small
replicate counts would make anti-conservative), Šidák over channels, tiles and levels, BH over
pixels. The union bound gives away the correlation between looks; O'Brien–Fleming spending
keeps almost all of ``alpha`` for the last look (94 % at the CI scene level), so a pass costs
well under 1 % in detectable bias against the fixed-sample test.

A pass needs every look: an early look can only reject. A NaN or Inf fails at the look that sees
it (a deterministic failure, no level spent).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats

from oracle.stats.image_test import ImageVerdict, compare_images

# Looks after 3/8, 1/2, 3/4 and all of each side's replicates (6, 8, 12, 16 of 16): a look at a
# quarter (4 replicates, 3 degrees of freedom) is spent 1e-15 at the CI level and could only
# reject a bias hundreds of standard errors large; its renders are better spent on the next.
LOOK_FRACTIONS = (0.375, 0.5, 0.75, 1.0)
MIN_LOOK_REPLICATES = 4  # per side: Welch's t needs 2, its tails are usable from about 3 dof
P_FLOOR = 1e-300  # the sequential p-value's resolution (a p-value of 0 underflows)
# Each look's level grows with the design's level up to about 0.33 (then the last looks'
# increments shrink as the first ones take more): the sequential p-value is searched below
# P_CAP and reported as 1 above it, which keeps it valid (P(p <= x) <= x for every x).
P_CAP = 0.25


def _log_spent(alpha: float, tau: float) -> float:
    """log of the O'Brien–Fleming-type spending function: log(2 - 2 Phi(z_{1-alpha/2}/sqrt(tau)))
    (logs, so that tiny early spends do not underflow)."""
    z = float(stats.norm.isf(0.5 * alpha))
    return math.log(2.0) + float(stats.norm.logsf(z / math.sqrt(tau)))


def spent(alpha: float, tau: float) -> float:
    """Level spent by information fraction ``tau`` in (0, 1]; ``spent(alpha, 1) == alpha``."""
    return math.exp(_log_spent(alpha, tau)) if tau < 1.0 else alpha


def log_increments(alpha: float, taus: tuple[float, ...]) -> list[float]:
    """log of each look's level, spent(tau_j) - spent(tau_{j-1}) (the last: alpha - spent)."""
    out, prev = [], -math.inf
    for tau in taus:
        cur = math.log(alpha) if tau >= 1.0 else _log_spent(alpha, tau)
        # log(e^cur - e^prev) without cancelling the small early spends to 0
        out.append(cur + math.log1p(-math.exp(prev - cur)) if prev > -math.inf else cur)
        prev = cur
    return out


@dataclass(frozen=True)
class Look:
    """One planned look: how many replicates of each side it sees and the level it may spend."""

    replicates: tuple[int, int]  # (test side a, reference side b)
    information: float  # tau: the mean fraction of both sides' replicates
    level: float


def look_schedule(k_a: int, k_b: int, alpha: float,
                  fractions: tuple[float, ...] = LOOK_FRACTIONS) -> list[Look]:
    """The looks for K_a and K_b replicates per side, fixed before any replicate is drawn (they
    depend on the budget only, never on timing). Fractions that round to the same replicate
    counts, or below MIN_LOOK_REPLICATES, merge into the next look; the last look sees all."""
    if k_a < 2 or k_b < 2:
        raise ValueError("a look needs at least 2 replicates on each side")
    sizes: list[tuple[int, int]] = []
    for f in sorted(set(fractions) | {1.0}):
        n = (max(min(k_a, MIN_LOOK_REPLICATES), math.ceil(f * k_a)),
             max(min(k_b, MIN_LOOK_REPLICATES), math.ceil(f * k_b)))
        n = (min(n[0], k_a), min(n[1], k_b))
        if not sizes or n != sizes[-1]:
            sizes.append(n)
    taus = tuple(0.5 * (a / k_a + b / k_b) for a, b in sizes)
    levels = [math.exp(x) for x in log_increments(alpha, taus)]
    return [Look(n, tau, lv) for n, tau, lv in zip(sizes, taus, levels, strict=True)]


@dataclass
class LookResult:
    look: Look
    p_value: float  # the three-level (fixed-sample) p-value of the replicates so far
    rejected: bool  # p at or below the look's level, or a NaN / Inf seen

    def to_json(self) -> dict[str, Any]:
        return {"replicates": list(self.look.replicates), "information": self.look.information,
                "level": self.look.level, "p_value": self.p_value, "rejected": self.rejected}


def sequential_p_value(looks: list[LookResult]) -> float:
    """The smallest suite-free level at which the same design (the same looks, spending scaled
    to that level) would have rejected by the look it stopped at: a valid p-value for the
    sequential test (P(p <= x) <= x under no bias) because the rejection regions are nested in
    the level (each increment grows with it, up to P_CAP). Found by bisection on log(level)."""
    taus = tuple(r.look.information for r in looks)
    if not looks:
        return 1.0
    log_p = [math.log(r.p_value) if r.p_value > 0 else -math.inf for r in looks]

    def rejects(log_level: float) -> bool:
        incs = log_increments(math.exp(log_level), taus)
        return any(lp <= inc for lp, inc in zip(log_p, incs, strict=True))

    lo, hi = math.log(P_FLOOR), math.log(P_CAP)
    if rejects(lo):
        return 0.0
    if not rejects(hi):
        return 1.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if rejects(mid) else (mid, hi)
    return math.exp(hi)


@dataclass
class SequentialVerdict:
    alpha: float  # the scene's level, spent over the looks
    planned: list[Look]
    looks: list[LookResult]  # the looks taken (the last one decided)
    verdict: ImageVerdict  # the three-level verdict of the last look taken
    fractions: tuple[float, ...] = field(default=LOOK_FRACTIONS)

    @property
    def passed(self) -> bool:
        return len(self.looks) == len(self.planned) and not self.looks[-1].rejected

    @property
    def stopped_early(self) -> bool:
        return len(self.looks) < len(self.planned)

    @property
    def p_value(self) -> float:
        return sequential_p_value(self.looks)

    def to_json(self) -> dict[str, Any]:
        return {
            "design": "group-sequential, Lan-DeMets O'Brien-Fleming-type spending, union bound",
            "alpha": self.alpha,
            "passed": self.passed,
            "stopped_early": self.stopped_early,
            "sequential_p_value": self.p_value,
            "planned": [{"replicates": list(lk.replicates), "information": lk.information,
                         "level": lk.level} for lk in self.planned],
            "looks": [r.to_json() for r in self.looks],
        }


class SequentialTest:
    """Feed it the replicates look by look; it says when to stop.

    ``next_replicates`` is how many replicates per side the next look needs (cumulative);
    ``look(a, b)`` judges the first that many of each side. Replicates must be the same
    whichever batches they came in (replicate k has seed k), so that a run judged in batches and
    one judged all at once (calibration) reach the same decisions."""

    def __init__(self, k_a: int, k_b: int, alpha: float, weights: np.ndarray | None,
                 fractions: tuple[float, ...] = LOOK_FRACTIONS):
        self.alpha = alpha
        self.weights = weights
        self.fractions = fractions
        self.planned = look_schedule(k_a, k_b, alpha, fractions)
        self.looks: list[LookResult] = []
        self.verdict: ImageVerdict | None = None

    @property
    def done(self) -> bool:
        return len(self.looks) == len(self.planned) or bool(self.looks and self.looks[-1].rejected)

    @property
    def next_replicates(self) -> tuple[int, int]:
        return self.planned[len(self.looks)].replicates

    def look(self, a: np.ndarray, b: np.ndarray) -> LookResult:
        if self.done:
            raise RuntimeError("the sequential test has already decided")
        plan = self.planned[len(self.looks)]
        k_a, k_b = plan.replicates
        if len(a) < k_a or len(b) < k_b:
            raise ValueError(f"look {len(self.looks) + 1} needs {plan.replicates} replicates, "
                             f"got {(len(a), len(b))}")
        v = compare_images(a[:k_a], b[:k_b], plan.level, self.weights)
        bad = bool(v.nonfinite["a"] or v.nonfinite["b"])
        result = LookResult(plan, v.p_value, bad or v.p_value <= plan.level)
        self.looks.append(result)
        self.verdict = v
        return result

    def result(self) -> SequentialVerdict:
        if self.verdict is None:
            raise RuntimeError("no look taken yet")
        return SequentialVerdict(self.alpha, self.planned, self.looks, self.verdict,
                                 self.fractions)


def sequential_compare(a: np.ndarray, b: np.ndarray, alpha: float,
                       weights: np.ndarray | None = None,
                       fractions: tuple[float, ...] = LOOK_FRACTIONS) -> SequentialVerdict:
    """All replicates in hand (A/A calibration, synthetic tests): the looks a batched run takes,
    on prefixes of a and b, stopping where it would stop."""
    test = SequentialTest(len(a), len(b), alpha, weights, fractions)
    while not test.done:
        test.look(a, b)
    return test.result()
