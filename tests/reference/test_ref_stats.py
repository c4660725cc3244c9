"""oracle.stats.image_compare.compare on synthetic replicates: exact data passes, a small coherent
bias or a single bad pixel fails (the companions every statistical test here relies on)."""

from __future__ import annotations

import numpy as np

from oracle.stats.image_compare import compare

K, H, W = 16, 24, 24


def replicates(seed: int, bias: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    truth = np.linspace(0.5, 2.0, H * W * 3).reshape(H, W, 3)
    reps = truth + bias + rng.normal(0.0, 0.1, (K, H, W, 3))
    return reps.mean(0), reps.var(0, ddof=1) / K


def truth() -> np.ndarray:
    return np.linspace(0.5, 2.0, H * W * 3).reshape(H, W, 3)


def test_unbiased_estimates_pass_at_the_stated_rate():
    failures = sum(not compare(*replicates(s), K, truth()).passed for s in range(40))
    assert failures <= 2  # family-wise level 1e-3 per check


def test_two_sample_unbiased_passes():
    a, b = replicates(1), replicates(2)
    assert compare(a[0], a[1], K, b[0], b[1], K).passed


def test_small_coherent_bias_fails_on_the_aggregate():
    # 0.1 sigma of one replicate is invisible per pixel but not over 1728 values
    verdict = compare(*replicates(3, bias=0.1 * 0.1), K, truth())
    assert not verdict.passed and abs(verdict.aggregate_z) > verdict.z_threshold


def test_one_bad_pixel_fails_per_pixel():
    mean, var = replicates(4)
    mean[5, 7, 1] += 1.0
    verdict = compare(mean, var, K, truth())
    assert not verdict.passed and verdict.max_abs_t > verdict.t_threshold


def test_exact_values_and_nans():
    mean, var = replicates(5)
    var[0, 0] = 0.0
    mean[0, 0] = truth()[0, 0] + 1e-3
    assert not compare(mean, var, K, truth()).passed
    mean, var = replicates(5)
    mean[3, 3, 0] = np.nan
    assert not compare(mean, var, K, truth()).passed
