"""Moments of independent replicates: the one definition both renderers' replicate runs use."""

from __future__ import annotations

import numpy as np


def replicate_moments(images: list[np.ndarray] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mean, variance of the mean) of K replicate images stacked on axis 0: the unbiased
    sample variance of the replicates divided by K. NaN pixels stay NaN (callers count them)."""
    stack = np.asarray(images, dtype=np.float64)
    k = stack.shape[0]
    if k < 2:
        raise ValueError("a variance needs at least 2 replicates")
    with np.errstate(invalid="ignore"):
        return stack.mean(axis=0), stack.var(axis=0, ddof=1) / k
