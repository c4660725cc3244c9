"""The image test the Mitsuba-side tests use (oracle.stats.image_test.compare_images, two samples
of replicate images) on synthetic replicates whose pixels are correlated as a renderer's are
(each replicate's random shift moves many pixels together): unbiased data passes at the stated
rate, a small coherent bias, a single bad pixel and a NaN fail (the companions every statistical
test here relies on). A pixel-independent aggregate, as the removed image_compare made, fails the
same unbiased data far above its level."""

from __future__ import annotations

import numpy as np
from scipy import stats

from oracle.stats.image_test import compare_images

K, H, W = 16, 24, 24
ALPHA = 1e-3
SHIFT_SD = 0.02  # per replicate, shared by every pixel: the correlation inside one replicate


def truth() -> np.ndarray:
    return np.linspace(0.5, 2.0, H * W * 3).reshape(H, W, 3)


def replicates(seed: int, bias: float = 0.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    shift = SHIFT_SD * rng.standard_normal((K, 1, 1, 1))
    return truth() * (1 + bias + shift) + rng.normal(0.0, 0.1, (K, H, W, 3))


def pixel_independent_aggregate_rejects(a: np.ndarray, b: np.ndarray) -> bool:
    """The removed rule: sum of pixel differences over the root sum of pixel variances, normal,
    per channel at Šidák level (pixels treated as independent)."""
    diff = a.mean(0) - b.mean(0)
    var = a.var(0, ddof=1) / K + b.var(0, ddof=1) / K
    z = diff.sum(axis=(0, 1)) / np.sqrt(var.sum(axis=(0, 1)))
    return bool(np.any(np.abs(z) > stats.norm.isf(0.5 * (1 - (1 - ALPHA) ** (1 / 3)))))


def test_unbiased_replicates_pass_at_the_stated_rate() -> None:
    pairs = [(replicates(2 * s), replicates(2 * s + 1)) for s in range(20)]
    failures = sum(not compare_images(a, b, ALPHA).passed for a, b in pairs)
    assert failures <= 1  # P(>= 2 of 20 at 1e-3) < 2e-4
    naive = sum(pixel_independent_aggregate_rejects(a, b) for a, b in pairs)
    assert naive >= 10  # the shared shift makes the pixel-sum standard error far too small


def test_small_coherent_bias_fails_on_the_image_level() -> None:
    # 5 % of the image (7 se of the image mean): invisible per pixel (0.1 noise), not in the mean
    verdict = compare_images(replicates(3, bias=0.05), replicates(4), ALPHA)
    assert not verdict.passed and verdict.level("image").p_value <= ALPHA


def test_one_bad_pixel_fails_on_the_pixel_level() -> None:
    a = replicates(5)
    a[:, 5, 7, 1] += 1.0
    verdict = compare_images(a, replicates(6), ALPHA)
    assert not verdict.passed and verdict.level("pixel").p_value <= ALPHA


def test_a_nan_fails() -> None:
    a = replicates(7)
    a[3, 3, 3, 0] = np.nan
    verdict = compare_images(a, replicates(8), ALPHA)
    assert not verdict.passed and verdict.nonfinite["a"] == 1
