"""Two-sample tests of replicate data: is renderer A's expectation renderer B's?

The unit of independence is the replicate. A *statistic* of a replicate (a pixel, the mean of a
16x16 tile, the mean of the whole image) is one number per replicate; its K values on each side
are independent, so Welch's t with Welch–Satterthwaite degrees of freedom is valid for it
whatever the correlation between the pixels inside one replicate (they share that replicate's
random shifts: a pixel-sum standard error would be 2-3x too small, measured on cornell).

Float rounding: two renderers computing the same noiseless value (a directly seen constant
environment) differ by a few ulps, deterministically, with zero variance across replicates. A
relative precision floor ``REL_PRECISION`` enters the standard error as one more noise term,
so such values pass while any difference above float32 precision is still tested. It is 100x
below the smallest bias the battery targets (0.5 %).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

REL_PRECISION = 1e-5


@dataclass
class WelchResult:
    """Element-wise Welch test of mean(a) - mean(b); arrays of the statistic's shape."""

    diff: np.ndarray  # mean_a - mean_b
    se: np.ndarray  # standard error of diff (with the precision floor)
    dof: np.ndarray  # Welch–Satterthwaite degrees of freedom
    t: np.ndarray
    p: np.ndarray  # two-sided
    mean_b: np.ndarray
    noisy: np.ndarray  # bool: some replicate variance on either side (else p is 1 or a ulp test)

    def mdb(self, per_test_level: float) -> np.ndarray:
        """Smallest |bias| the test rejects at ``per_test_level`` (50 % power): threshold x se."""
        return stats.t.isf(0.5 * per_test_level, self.dof) * self.se

    def rel_mdb(self, per_test_level: float) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.mdb(per_test_level) / np.abs(self.mean_b)


def welch(a: np.ndarray, b: np.ndarray) -> WelchResult:
    """a: (Ka, ...) and b: (Kb, ...) replicate values of the same statistic(s)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    ka, kb = a.shape[0], b.shape[0]
    if ka < 2 or kb < 2:
        raise ValueError("Welch's test needs at least 2 replicates on each side")
    ma, mb = a.mean(axis=0), b.mean(axis=0)
    va = a.var(axis=0, ddof=1) / ka  # variance of each mean
    vb = b.var(axis=0, ddof=1) / kb
    floor = (REL_PRECISION * np.maximum(np.abs(ma), np.abs(mb))) ** 2
    se2 = va + vb + floor
    with np.errstate(divide="ignore", invalid="ignore"):
        # The floor is known exactly (infinite dof): it only adds to the denominator's sum.
        denom = va**2 / (ka - 1) + vb**2 / (kb - 1)
        dof = np.where(denom > 0, se2**2 / np.where(denom > 0, denom, 1.0), np.inf)
        dof = np.maximum(dof, float(min(ka, kb) - 1))  # Welch's lower bound
        se = np.sqrt(se2)
        diff = ma - mb
        t = np.where(se > 0, diff / np.where(se > 0, se, 1.0), 0.0)
    p = 2.0 * stats.t.sf(np.abs(t), dof)
    return WelchResult(diff=diff, se=se, dof=dof, t=t, p=p, mean_b=mb, noisy=(va + vb) > 0)


def tile_means(images: np.ndarray, tile: int) -> np.ndarray:
    """(K, H, W, C) -> (K, ceil(H/tile), ceil(W/tile), C): each replicate's mean over each tile
    (edge tiles average the pixels they have)."""
    k, h, w, c = images.shape
    th, tw = -(-h // tile), -(-w // tile)
    padded = np.zeros((k, th * tile, tw * tile, c))
    count = np.zeros((th * tile, tw * tile, 1))
    padded[:, :h, :w] = images
    count[:h, :w] = 1.0
    sums = padded.reshape(k, th, tile, tw, tile, c).sum(axis=(2, 4))
    n = count.reshape(th, tile, tw, tile, 1).sum(axis=(1, 3))
    return sums / n
