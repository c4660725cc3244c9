"""One-sample tests of replicate data against a closed form: is a renderer's expectation the
value a formula gives?

The unit of independence is the replicate (as in oracle.stats.welch): a statistic of one
replicate (a region's mean, one pixel) has K independent values, its mean a standard error
estimated from those K values, so the studentised difference follows Student's t with K - 1
degrees of freedom. A normal quantile in its place understates the threshold: at K = 16 and a
two-sided level of 2.6e-5 the normal 4.21 against t(15)'s 5.97, a false-alarm rate of 7.6e-4
(tests/oracle/stats/test_one_sample.py measures it in a synthetic A/A).

Two uses: a bound ``|mean - expected| <= tolerance + t se`` (the stress battery's energy check,
where a stated tolerance absorbs what the closed form cannot resolve, so the level is at most the
one stated), and an image test of replicate images against an expected image (image level: a
region's mean per replicate; pixel level: every pixel, Benjamini–Hochberg; Šidák over the two).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from oracle.stats.corrections import benjamini_hochberg, sidak_combine

KINDS = ("equal", "at_most")


def t_quantile(level: float, replicates: int, kind: str = "equal") -> float:
    """The rejection threshold of the studentised difference at ``level``: two-sided for
    "equal", one-sided (only an excess counts) for "at_most"."""
    if kind not in KINDS:
        raise ValueError(f"kind {kind!r}: one of {KINDS}")
    if replicates < 2:
        raise ValueError("a t test needs at least 2 replicates")
    tail = level / 2 if kind == "equal" else level
    return float(stats.t.isf(tail, replicates - 1))


@dataclass(frozen=True)
class TBound:
    measured: float
    expected: float
    se: float  # standard error of the mean of the K values
    dof: int
    quantile: float  # t(dof) at the level (see t_quantile)
    tolerance: float
    kind: str

    @property
    def bound(self) -> float:
        return self.tolerance + self.quantile * self.se

    @property
    def error(self) -> float:
        d = self.measured - self.expected
        return abs(d) if self.kind == "equal" else d

    @property
    def passed(self) -> bool:
        return self.error <= self.bound


def t_bound(values: np.ndarray, expected: float, level: float, tolerance: float = 0.0,
            kind: str = "equal") -> TBound:
    """``values``: the K independent replicate values of one statistic."""
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    k = v.size
    q = t_quantile(level, k, kind)
    se = float(v.std(ddof=1) / math.sqrt(k))
    return TBound(float(v.mean()), float(expected), se, k - 1, q, float(tolerance), kind)


def t_test(values: np.ndarray, expected: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Element-wise two-sided one-sample t test over axis 0 (K replicates): (t, p). An element
    whose replicates do not vary has p 1 where it equals the expectation and 0 where not."""
    v = np.asarray(values, dtype=np.float64)
    k = v.shape[0]
    if k < 2:
        raise ValueError("a t test needs at least 2 replicates")
    diff = v.mean(axis=0) - np.asarray(expected, dtype=np.float64)
    se = v.std(axis=0, ddof=1) / math.sqrt(k)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(se > 0, diff / np.where(se > 0, se, 1.0), np.where(diff == 0, 0.0, np.inf))
    return t, 2.0 * stats.t.sf(np.abs(t), k - 1)


@dataclass(frozen=True)
class ExpectationVerdict:
    passed: bool
    p_value: float  # Šidák over the two levels
    image_p: float  # the region's mean, per channel, Šidák over the channels
    pixel_q: float  # min BH q over pixels x channels
    nonfinite: int  # replicate values that are NaN / Inf (any fails the test)
    pixels: int

    def __str__(self) -> str:
        return (f"{'PASS' if self.passed else 'FAIL'} p={self.p_value:.3g} (image p "
                f"{self.image_p:.3g}, pixel min q {self.pixel_q:.3g}, {self.pixels} pixels, "
                f"{self.nonfinite} non-finite)")


def compare_to_expectation(images: np.ndarray, expected: np.ndarray, alpha: float,
                           mask: np.ndarray | None = None) -> ExpectationVerdict:
    """(K, H, W, C) replicate images against an expected (H, W, C) image (or one that broadcasts
    to it) over the (H, W) ``mask`` (default: every pixel), at family-wise level ``alpha``."""
    x = np.asarray(images, dtype=np.float64)
    e = np.broadcast_to(np.asarray(expected, dtype=np.float64), x.shape[1:])
    m = np.ones(x.shape[1:3], bool) if mask is None else np.asarray(mask, bool)
    a, b = x[:, m, :], e[m, :]  # (K, N, C), (N, C)
    bad = int((~np.isfinite(a)).sum() + (~np.isfinite(b)).sum())
    if bad or not a.size:
        return ExpectationVerdict(False, 0.0, 0.0, 0.0, bad, int(m.sum()))
    _, p_image = t_test(a.mean(axis=1), b.mean(axis=0))  # (C,)
    _, p_pixel = t_test(a, b)
    image_p = sidak_combine(p_image.reshape(-1))
    pixel_q = float(benjamini_hochberg(p_pixel).min())
    p = sidak_combine([image_p, pixel_q])
    return ExpectationVerdict(p > alpha, p, image_p, pixel_q, 0, int(m.sum()))
