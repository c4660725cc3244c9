"""Budgets from a power target (oracle.stats.allocation) on known noise: the Neyman split with
costs beats any other split of the same time, the predicted detectable bias meets the target,
a synthetic run at the sized budget achieves it, and the cap binds. The companion: an
allocation that ignores the costs (equal samples) needs more time for the same target."""

from __future__ import annotations

import numpy as np
import pytest

from oracle.stats.allocation import allocate, predicted_rel_mdb, spp_steps, step_down, step_up
from oracle.stats.welch import welch

K = (16, 16)
LEVEL = 1e-5
PIXELS = 64 * 64


def test_steps_are_coarse_and_round_the_right_way():
    assert spp_steps(64) == [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64]
    assert step_up(5) == 6 and step_down(5) == 4 and step_up(6) == 6 and step_down(0.3) == 1


def test_the_sized_budget_meets_the_target_in_less_time_than_an_even_split():
    s = (0.8, 0.3)  # the test side is noisier per sample
    a = allocate([s], K, PIXELS, 0.005, LEVEL, cap_seconds=1e9)
    assert not a.capped and a.predicted_rel_mdb <= 0.005
    assert a.spp[0] > a.spp[1]  # more samples where the noise is, against the cost
    # the companion: equal spp on both sides reaching the same target costs more
    even = next(n for n in spp_steps()
                if predicted_rel_mdb(s, K, (n, n), LEVEL) <= 0.005)
    cost_even = sum(k * even * c * PIXELS for k, c in zip(K, (0.55e-6, 0.17e-6), strict=True))
    assert a.nominal_seconds < cost_even


def test_a_synthetic_run_at_the_sized_budget_achieves_the_predicted_power():
    rng = np.random.default_rng(3)
    s = (0.6, 0.4)
    a = allocate([s], K, PIXELS, 0.01, LEVEL, cap_seconds=1e9)
    achieved = []
    for _ in range(50):  # replicate means of spp samples with relative sd s / sqrt(spp)
        x = 1.0 + s[0] / np.sqrt(a.spp[0]) * rng.normal(size=K[0])
        y = 1.0 + s[1] / np.sqrt(a.spp[1]) * rng.normal(size=K[1])
        achieved.append(float(welch(x, y).rel_mdb(LEVEL)))
    assert np.median(achieved) == pytest.approx(a.predicted_rel_mdb, rel=0.15)
    assert np.median(achieved) <= 0.01 * 1.1


def test_the_cap_binds_and_says_so():
    a = allocate([(0.8, 0.3)], K, PIXELS, 0.0005, LEVEL, cap_seconds=5.0)
    assert a.capped and a.nominal_seconds <= 5.0 and a.predicted_rel_mdb > 0.0005


def test_the_cheapest_channel_is_sized_and_a_black_one_skipped():
    a = allocate([(np.nan, 0.3), (0.9, 0.9), (0.5, 0.5)], K, PIXELS, 0.01, LEVEL, 1e9)
    assert a.channel == 2
    with pytest.raises(ValueError):
        allocate([(0.0, 0.3)], K, PIXELS, 0.01, LEVEL, 1e9)
