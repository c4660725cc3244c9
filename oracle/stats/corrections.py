"""Multiple-testing corrections: the one definition of Šidák, Holm and Benjamini–Hochberg every
verdict uses."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import stats


def sidak(alpha: float, n_tests: int) -> float:
    """Per-test level giving family-wise level ``alpha`` over ``n_tests`` independent tests."""
    return 1.0 - (1.0 - alpha) ** (1.0 / max(1, n_tests))


def sidak_z(alpha: float, n_tests: int) -> float:
    """Two-sided normal quantile for a per-test Šidák level (for z-tests of MC estimates)."""
    return float(stats.norm.isf(0.5 * sidak(alpha, n_tests)))


def sidak_combine(p_values: Sequence[float]) -> float:
    """Family p-value of the smallest of m independent p-values: 1 - (1 - min p)^m. Rejecting
    it at alpha is rejecting any member at sidak(alpha, m)."""
    p = np.asarray(p_values, dtype=np.float64)
    if p.size == 0:
        return 1.0
    return float(-np.expm1(p.size * np.log1p(-min(float(p.min()), 1.0 - 1e-300))))


def holm(p_values: Sequence[float], alpha: float) -> np.ndarray:
    """Holm's step-down rejections (family-wise level ``alpha``, any dependence)."""
    p = np.asarray(p_values, dtype=np.float64)
    order = np.argsort(p)
    reject = np.zeros(p.size, dtype=bool)
    for rank, i in enumerate(order):
        if p[i] > alpha / (p.size - rank):
            break
        reject[i] = True
    return reject


def benjamini_hochberg(p_values: np.ndarray) -> np.ndarray:
    """BH-adjusted p-values (q-values), same shape. Rejecting q <= alpha controls the false
    discovery rate at alpha; when every null is true (an unbiased renderer) that is the
    probability of any rejection, so min(q) is a valid family p-value for 'no pixel is biased'
    (independent or positively dependent tests, as neighbouring pixels are)."""
    p = np.asarray(p_values, dtype=np.float64)
    flat = p.reshape(-1)
    m = flat.size
    if m == 0:
        return p.copy()
    order = np.argsort(flat)
    scaled = flat[order] * m / np.arange(1, m + 1)
    q_sorted = np.minimum.accumulate(scaled[::-1])[::-1]
    q = np.empty(m)
    q[order] = np.minimum(q_sorted, 1.0)
    return q.reshape(p.shape)
