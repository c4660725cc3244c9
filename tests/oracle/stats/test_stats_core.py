"""The statistics core on synthetic replicates, where the truth is known: Welch's test, the
Benjamini–Hochberg family p-value, tile means, pilot weights and the three-level image verdict.
Each check has its failing companion; the A/A ones also show the old pixel-sum standard error
failing where the replicate-level statistic holds its level."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from engines.replicates import ReplicateResult, replicate_seed, replicate_seeds
from oracle.stats.corrections import benjamini_hochberg, holm, sidak, sidak_combine
from oracle.stats.image_test import TILE, compare_images, pilot_weights
from oracle.stats.welch import REL_PRECISION, tile_means, welch

K, H, W, C = 16, 32, 32, 3


def correlated_replicates(rng: np.random.Generator, k: int = K, shared: float = 0.05,
                          noise: float = 0.1) -> np.ndarray:
    """Replicates whose pixels share a per-replicate random offset (as one seed's QMC shift is
    shared by all pixels of a render) on top of independent pixel noise."""
    truth = np.linspace(0.5, 2.0, H * W * C).reshape(H, W, C)
    return (truth + shared * rng.normal(size=(k, 1, 1, 1))
            + noise * rng.normal(size=(k, H, W, C)))


def test_welch_matches_scipy():
    rng = np.random.default_rng(1)
    a, b = rng.normal(0, 1, (12, 5)), rng.normal(0.3, 2, (20, 5))
    res = welch(a, b)
    ref = stats.ttest_ind(a, b, equal_var=False, axis=0)
    np.testing.assert_allclose(res.t, ref.statistic, rtol=1e-6)
    np.testing.assert_allclose(res.p, ref.pvalue, rtol=1e-5)


def test_welch_precision_floor_passes_ulp_differences_and_fails_real_ones():
    a = np.full((8, 2), 1.0)
    b = np.full((8, 2), 1.0 + 3e-7)  # a few float32 ulps, zero variance on both sides
    assert np.all(welch(a, b).p > 0.5)
    b_real = np.full((8, 2), 1.0 + 100 * REL_PRECISION)
    assert np.all(welch(a, b_real).p < 1e-10)


def test_bh_family_p_is_valid_and_keeps_power():
    rng = np.random.default_rng(2)
    null_min_q = [benjamini_hochberg(rng.uniform(size=500)).min() for _ in range(400)]
    assert np.mean(np.array(null_min_q) <= 0.05) <= 0.05 + 3 * np.sqrt(0.05 * 0.95 / 400)
    p = rng.uniform(size=1000)
    p[:50] = 1e-5  # 5 % of the tests carry a signal none would pass Bonferroni alone with
    assert benjamini_hochberg(p).min() < 1e-3 < 1e-5 * p.size


def test_corrections():
    assert sidak(0.01, 1) == pytest.approx(0.01)
    assert sidak_combine([0.2, sidak(0.01, 3), 0.9]) == pytest.approx(0.01)
    assert list(holm([0.001, 0.04, 0.03, 0.5], 0.05)) == [True, False, False, False]


def test_tile_means_average_the_pixels_each_tile_has():
    x = np.arange(2 * 20 * 20 * 1, dtype=float).reshape(2, 20, 20, 1)
    t = tile_means(x, TILE)
    assert t.shape == (2, 2, 2, 1)
    assert t[1, 1, 1, 0] == pytest.approx(x[1, 16:, 16:, 0].mean())


def test_replicate_seeds_are_one_definition():
    assert replicate_seeds(3, 2, "vulkan") == [3 * 7919, 3 * 7919 + 1]
    assert replicate_seed(3, 1, "mitsuba") == 3 * 1_000_003 + 1
    r = ReplicateResult.from_images("vulkan", [np.zeros((2, 2, 3)), np.ones((2, 2, 3))],
                                    [0, 1], 4, [0.1, 0.2])
    assert r.replicates == 2 and r.mean[0, 0, 0] == 0.5 and r.images.dtype == np.float32


def test_aa_p_values_are_uniform_under_shared_replicate_noise():
    """Each level's raw p-values are uniform A/A; the scene's family p-value (Šidák over three
    positively dependent levels) is conservative: never more small values than uniform."""
    rng = np.random.default_rng(3)
    image_p, tile_p, scene_p = [], [], []
    for _ in range(60):
        v = compare_images(correlated_replicates(rng), correlated_replicates(rng), 1e-3)
        image_p.extend(v.image_p.tolist())
        tile_p.extend(v.tile_p[0, 0].tolist())  # one tile: independent across runs
        scene_p.append(v.p_value)
    assert stats.kstest(image_p, "uniform").pvalue > 1e-3
    assert stats.kstest(tile_p, "uniform").pvalue > 1e-3
    assert stats.kstest(scene_p, "uniform", alternative="greater").pvalue > 1e-3
    assert sum(x <= 1e-3 for x in scene_p) == 0


def test_the_pixel_sum_standard_error_fails_the_same_aa_check():
    """The companion: the old aggregate (sum of pixel differences over the square root of the
    summed pixel variances) treats the pixels of one replicate as independent; with a shared
    per-replicate offset its z is far too large and its p-values pile up near 0."""
    rng = np.random.default_rng(3)
    p = []
    for _ in range(60):
        a, b = correlated_replicates(rng), correlated_replicates(rng)
        d = a.mean(0) - b.mean(0)
        v = a.var(0, ddof=1) / K + b.var(0, ddof=1) / K
        z = d[..., 0].sum() / np.sqrt(v[..., 0].sum())
        p.append(2 * stats.norm.sf(abs(z)))
    assert stats.kstest(p, "uniform", alternative="greater").pvalue < 1e-3


def test_a_coherent_bias_is_found_at_the_image_level():
    rng = np.random.default_rng(4)
    a, b = correlated_replicates(rng), correlated_replicates(rng)
    v0 = compare_images(a, b, 1e-3)
    v = compare_images(a * (1 + 2 * v0.rel_mdb_image), b, 1e-3)
    assert v0.passed and not v.passed and v.level("image").p_value < 1e-3


def test_a_local_bias_is_found_at_the_tile_level():
    rng = np.random.default_rng(5)
    a, b = correlated_replicates(rng, shared=0.0), correlated_replicates(rng, shared=0.0)
    a[:, :TILE, TILE:] *= 1.03
    v = compare_images(a, b, 1e-3)
    assert not v.passed and v.level("tile").worst["index"][:2] == [0, 1]


def test_one_pixel_is_found_at_the_pixel_level():
    rng = np.random.default_rng(6)
    a, b = correlated_replicates(rng), correlated_replicates(rng)
    a[:, 3, 4, 2] += 0.5
    v = compare_images(a, b, 1e-3)
    assert not v.passed and v.level("pixel").worst["index"] == [3, 4, 2]


def test_bias_interval_covers_the_truth_and_the_detectable_bias_scales():
    rng = np.random.default_rng(7)
    a, b = correlated_replicates(rng), correlated_replicates(rng)
    v = compare_images(a * 1.004, b, 1e-3)
    lo, hi = v.rel_bias_ci
    assert lo < 0.004 < hi
    big = compare_images(correlated_replicates(rng, k=64), correlated_replicates(rng, k=64), 1e-3)
    assert big.rel_mdb_image < v.rel_mdb_image  # 4x the replicates: about half the bias


def test_pilot_weights_are_positive_when_variances_span_many_decades():
    """A sun beside a shadow: variances from 1e-14 to 1e4 in one image. Every noisy pixel gets a
    finite positive weight (a summed-area box filter cancelled the small ones to 0 or below)."""
    rng = np.random.default_rng(4)
    var = 10.0 ** rng.uniform(-14, -12, (48, 64, 3))
    var[:24, :32] = 10.0 ** rng.uniform(2, 4, (24, 32, 3))  # the sun, above-left of the shadow
    mean = np.ones_like(var)
    with np.errstate(all="raise"):
        w = pilot_weights(mean, var)
    assert np.all(np.isfinite(w)) and np.all(w > 0)


def test_pilot_weights_skip_noiseless_pixels_and_cap():
    mean = np.ones((8, 8, 3))
    var = np.full((8, 8, 3), 1e-2)
    var[0, 0] = 0.0  # a directly seen constant env: tested at the pixel level, not weighted
    var[4, 4] = 1e-9  # a pilot that missed the tail
    w = pilot_weights(mean, var)
    assert np.all(w[0, 0] == 0.0) and w[4, 4].max() <= 20.0 * np.median(w[w > 0]) + 1e-9
    assert np.all(pilot_weights(mean, np.zeros_like(var)) == 1.0)


def test_non_finite_replicates_fail():
    rng = np.random.default_rng(8)
    a, b = correlated_replicates(rng), correlated_replicates(rng)
    a[2, 5, 5, 0] = np.inf
    v = compare_images(a, b, 1e-3)
    assert not v.passed and v.nonfinite == {"a": 1, "b": 0}
