"""The long-accumulation check's statistic (oracle.verdicts.stress.checks.long_run_p_value): its
stated level holds when the variance comes from 16 replicates (Student's t on 15 degrees of
freedom), where the normal quantile it used before is measured too liberal; and it rejects a
long run that is off by a few standard errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import binomtest, norm

from oracle.verdicts.stress.checks import long_run_p_value

K, SHORT, FRAMES, RUNS, ALPHA = 16, 256, 100_000, 20_000, 0.01


def _null_draws(rng: np.random.Generator, shift_sd: float = 0.0):
    """RUNS independent (long mean, K replicate means) under the check's model: per-sample
    variance 1, so a replicate mean has variance 1 / SHORT and the long run 1 / FRAMES."""
    reps = rng.normal(1.0, SHORT**-0.5, size=(RUNS, K))
    long = rng.normal(1.0, FRAMES**-0.5, size=RUNS)
    se_true = (1 / FRAMES + 1 / (SHORT * K)) ** 0.5
    return long + shift_sd * se_true, reps


def test_the_level_holds_with_the_variance_estimated_from_16_replicates():
    long, reps = _null_draws(np.random.default_rng(11))
    p = np.array([long_run_p_value(a, r, SHORT, FRAMES) for a, r in zip(long, reps, strict=True)])
    alarms = int((p <= ALPHA).sum())
    # the stated level is inside the two-sided 99.9 % interval of the measured rate
    low, high = binomtest(alarms, RUNS).proportion_ci(0.999)
    assert low <= ALPHA <= high, (alarms, RUNS)


def test_the_normal_quantile_it_replaces_is_too_liberal():
    """The companion: the old 2 * norm.sf(|z|) on the same draws alarms far above its level."""
    long, reps = _null_draws(np.random.default_rng(11))
    s2 = reps.var(axis=1, ddof=1)
    z = (long - reps.mean(axis=1)) / np.sqrt(s2 * SHORT / FRAMES + s2 / K)
    alarms = int((2 * norm.sf(np.abs(z)) <= ALPHA).sum())
    assert binomtest(alarms, RUNS, ALPHA, alternative="greater").pvalue < 1e-6


@pytest.mark.parametrize("shift", [6.0, -6.0])
def test_a_long_run_off_by_six_standard_errors_is_rejected(shift):
    long, reps = _null_draws(np.random.default_rng(5), shift)
    p = np.array([long_run_p_value(a, r, SHORT, FRAMES)
                  for a, r in zip(long[:2000], reps[:2000], strict=True)])
    assert (p <= ALPHA).mean() > 0.9
