"""oracle.stats.one_sample: the t rule holds its stated level in a seeded synthetic A/A where the
normal-quantile rule it replaced does not, and the image test against a closed form fails on a
biased or broken input."""

from __future__ import annotations

import numpy as np
from scipy import stats

from oracle.stats.one_sample import compare_to_expectation, t_bound, t_quantile

K = 16  # the stress battery's replicates per case
LEVEL = 2.6e-5  # the battery's per-test level (1e-3 Šidák over its tests)
TRIALS = 2_000_000  # 52 expected false alarms at LEVEL: an interval that can tell the rules apart
CONFIDENCE = 0.99


def clopper_pearson(alarms: int, n: int) -> tuple[float, float]:
    lo = stats.beta.ppf((1 - CONFIDENCE) / 2, alarms, n - alarms + 1) if alarms else 0.0
    hi = stats.beta.ppf(1 - (1 - CONFIDENCE) / 2, alarms + 1, n - alarms) if alarms < n else 1.0
    return float(lo), float(hi)


def studentised_aa(seed: int = 19) -> np.ndarray:
    """|mean - truth| / se of K normal replicate values, TRIALS times (truth known: an A/A)."""
    rng = np.random.default_rng(seed)
    out = np.empty(TRIALS)
    for start in range(0, TRIALS, 250_000):  # chunks keep the memory small
        x = rng.standard_normal((250_000, K))
        out[start:start + 250_000] = np.abs(x.mean(1)) / (x.std(1, ddof=1) / np.sqrt(K))
    return out


def test_t_rule_holds_the_level_where_the_z_rule_does_not() -> None:
    t = studentised_aa()
    z_alarms = int((t > stats.norm.isf(LEVEL / 2)).sum())  # the rule energy_check had
    t_alarms = int((t > t_quantile(LEVEL, K)).sum())
    z_lo, _ = clopper_pearson(z_alarms, TRIALS)
    t_lo, t_hi = clopper_pearson(t_alarms, TRIALS)
    print(f"A/A, K = {K}, level {LEVEL:g}, {TRIALS} trials: z rule {z_alarms} alarms "
          f"(rate {z_alarms / TRIALS:.3g}, {CONFIDENCE:.0%} CP lower {z_lo:.3g}); t rule "
          f"{t_alarms} (rate {t_alarms / TRIALS:.3g}, CP [{t_lo:.3g}, {t_hi:.3g}])")
    assert z_lo > LEVEL  # the old rule's false-alarm rate is shown above its stated level
    assert t_lo <= LEVEL <= t_hi  # the new one's interval holds the level


def test_t_bound_is_the_energy_check_and_fails_on_a_bias() -> None:
    rng = np.random.default_rng(5)
    values = 1.0 + 0.01 * rng.standard_normal(K)
    assert t_bound(values, 1.0, LEVEL).passed
    assert not t_bound(values, 1.02, LEVEL).passed  # 8 se off
    assert t_bound(values, 1.02, LEVEL, tolerance=0.03).passed  # a stated tolerance absorbs it
    assert t_bound(values, 1.02, LEVEL, kind="at_most").passed  # an upper bound: below is fine
    assert not t_bound(values, 0.98, LEVEL, kind="at_most").passed


def _images(seed: int, shift_sd: float = 0.05) -> np.ndarray:
    """K replicates of an 8x12 image whose pixels share each replicate's shift (correlated, as
    a renderer's pixels are through its random shifts)."""
    rng = np.random.default_rng(seed)
    truth = np.linspace(0.5, 2.0, 8 * 12 * 3).reshape(8, 12, 3)
    shift = shift_sd * rng.standard_normal((K, 1, 1, 1))
    return truth * (1 + shift) + 0.05 * rng.standard_normal((K, 8, 12, 3)), truth


def test_expectation_test_passes_an_unbiased_image_and_fails_broken_ones() -> None:
    alarms = sum(not compare_to_expectation(*_images(s), 1e-2).passed for s in range(100))
    assert alarms <= 5  # level 1e-2: P(> 5 of 100) < 1e-3
    x, truth = _images(200)
    assert not compare_to_expectation(x, truth * 1.05, 1e-3).passed  # a uniform 5 % bias
    wrong = truth.copy()
    wrong[3, 4, 1] += 1.0  # one bad pixel
    assert not compare_to_expectation(x, wrong, 1e-3).passed
    x[2, 1, 1, 0] = np.nan
    v = compare_to_expectation(x, truth, 1e-3)
    assert not v.passed and v.nonfinite == 1
    mask = np.zeros((8, 12), bool)
    mask[:, :6] = True
    right_half_off = truth.copy()
    right_half_off[:, 6:] *= 2  # outside the mask: not tested
    assert compare_to_expectation(_images(201)[0], right_half_off, 1e-3, mask).passed
