"""The bias floor's interval is a claim: measured on synthetic replicates with a known answer.
Heavy-tailed, unbiased images (a firefly that lights a block of pixels of one replicate at a
time) must have the floor's 95 % interval cover 0 about 95 % of the time; a biased one must be
caught. Also the curve point's bookkeeping against direct formulas."""

from __future__ import annotations

import numpy as np

from oracle.verdicts.convergence.error_curves import curve_point, floor_terms, jackknife_floor

K, H, W = 16, 16, 16  # K as the full report's converge levels
TRIALS = 400


def _replicates(rng: np.random.Generator, bias: float = 0.0) -> np.ndarray:
    """K replicates of an image of mean 1 + bias per pixel: light noise, plus, with probability
    0.2 per replicate, a firefly: an 8 x 8 block of pixels at +40 (all channels), placed
    uniformly; its expected contribution is subtracted so that the expectation stays 1."""
    x = 1.0 + 0.1 * rng.standard_normal((K, H, W, 3))
    for k in np.flatnonzero(rng.random(K) < 0.2):
        y, xx = rng.integers(0, H - 8), rng.integers(0, W - 8)
        x[k, y:y + 8, xx:xx + 8] += 40.0
    return x - 40.0 * 0.2 * _cover_probability()[None, :, :, None] + bias


def _cover_probability() -> np.ndarray:
    """P(a uniformly placed block covers pixel (i, j)): top-left corners in [0, H-8) x [0, W-8)."""
    rows = np.array([sum(y <= i < y + 8 for y in range(H - 8)) for i in range(H)]) / (H - 8)
    cols = np.array([sum(x <= j < x + 8 for x in range(W - 8)) for j in range(W)]) / (W - 8)
    return np.outer(rows, cols)


def _pixel_independent_interval(d: np.ndarray) -> tuple[float, float]:
    """The interval the floor used before: pixels treated as independent."""
    m = d.mean()
    half = 1.959963984540054 * d.std(ddof=1) / np.sqrt(d.size)
    return m - half, m + half


def test_the_synthetic_images_are_unbiased():
    rng = np.random.default_rng(11)
    means = np.array([_replicates(rng).mean() for _ in range(2000)])
    assert abs(means.mean() - 1.0) < 4.0 * means.std(ddof=1) / np.sqrt(means.size)


def test_the_jackknife_interval_covers_zero_at_its_level_on_heavy_tails():
    rng = np.random.default_rng(7)
    r, vr = np.ones((H, W, 3)), np.zeros((H, W, 3))
    jack = pixel = 0
    for _ in range(TRIALS):
        x = _replicates(rng)
        _, (lo, hi) = jackknife_floor(x, r, vr)
        jack += lo <= 0.0 <= hi
        plo, phi = _pixel_independent_interval(floor_terms(x, r, vr).reshape(-1))
        pixel += plo <= 0.0 <= phi
    # 95 % nominal (measured 0.93 at K = 16; 0.79 at K = 8: with few replicates a rare firefly
    # is still under-represented); 400 trials give about +-1.3 % of binomial noise.
    assert jack / TRIALS >= 0.88, jack / TRIALS
    # The old interval is the reason for the change: it covers 0 about 1 time in 10 here.
    assert pixel / TRIALS < 0.5, pixel / TRIALS


def test_the_floor_sees_a_bias():
    rng = np.random.default_rng(5)
    r, vr = np.ones((H, W, 3)), np.zeros((H, W, 3))
    x = 1.0 + 0.1 * rng.standard_normal((K, H, W, 3)) + 0.2  # bias 0.2: bias^2 = 0.04
    floor, (lo, hi) = jackknife_floor(x, r, vr)
    assert lo > 0.03 and abs(floor - 0.04) < 0.005 and hi - lo < 0.01


def test_curve_point_matches_direct_formulas():
    rng = np.random.default_rng(3)
    x = 1.0 + 0.1 * rng.standard_normal((K, 4, 4, 3))
    r, vr = np.full((4, 4, 3), 1.05), np.full((4, 4, 3), 1e-4)
    p = curve_point(x, [1.0] * K, r, vr, spp=4)
    assert np.isclose(p.mse, ((x - r) ** 2).mean() - 1e-4)
    assert np.isclose(p.bias2, (((x.mean(0) - r) ** 2) - x.var(0, ddof=1) / K - vr).mean())
    assert p.bias2_ci[0] < p.bias2 < p.bias2_ci[1] and p.replicates == K
