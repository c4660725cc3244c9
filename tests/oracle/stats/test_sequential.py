"""The sequential verdict on synthetic scenes, where the truth is known: its realised A/A
false-alarm rate is not above the stated level (Clopper–Pearson interval), with few replicates
per look (Welch's t at 3 to 30 degrees of freedom, correlated pixels, skewed noise, unequal
sides); the companions see looking repeatedly without spending inflate that rate, and a biased
input rejected before the last look. Seeds are fixed and never re-picked; each rate is tested at
a 95 % interval (one test each)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oracle.stats.image_test import compare_images
from oracle.stats.sequential import (
    LOOK_FRACTIONS,
    P_CAP,
    SequentialTest,
    log_increments,
    look_schedule,
    sequential_compare,
    sequential_p_value,
    spent,
)
from oracle.verdicts.image.calibrate import clopper_pearson

ALPHA = 0.05  # per synthetic scene: large enough that a rate is measurable in CI time
SCENES = 1200
H = W = 8
SPP = 16  # samples per replicate pixel: its noise is the mean of SPP skewed samples


def synthetic_pair(rng: np.random.Generator, k: int, bias: float = 0.0):
    """One synthetic scene's two sides: a smooth truth, a per-replicate offset shared by all
    pixels (one seed's QMC shift), skewed per-pixel noise (each replicate pixel the mean of SPP
    gamma samples, as a render's pixel is the mean of its spp), the reference side twice as
    noisy as the test side; ``bias`` multiplies the test side."""
    truth = np.linspace(0.5, 2.0, H * W * 3).reshape(H, W, 3)

    def side(noise: float) -> np.ndarray:
        shared = 0.05 * noise * rng.normal(size=(k, 1, 1, 1))
        gamma = rng.gamma(2.0 * SPP, 0.5 / SPP, size=(k, H, W, 3))  # mean 1, skewness 0.35
        skewed = noise * math.sqrt(SPP) * (gamma - 1.0)
        return truth * (1.0 + shared + skewed)

    return side(0.2) * (1.0 + bias), side(0.4)


def _false_alarms(k: int, seed: int, rule) -> int:
    rng = np.random.default_rng(seed)
    return sum(not rule(*synthetic_pair(rng, k)) for _ in range(SCENES))


@pytest.mark.parametrize("k", [8, 16])
def test_sequential_false_alarm_rate_is_within_the_level(k):
    """A/A over 1200 synthetic scenes per replicate count: the realised false-alarm rate of the
    sequential rule is not above ALPHA — its 95 % Clopper–Pearson interval starts at or below
    it (a rate of 1.5 ALPHA would put the interval above). With K = 8 the first look sees 4
    replicates per side (Welch dof 3 to 6)."""
    fails = _false_alarms(k, 19 + k, lambda a, b: sequential_compare(a, b, ALPHA).passed)
    lo, hi = clopper_pearson(fails, SCENES)
    print(f"K = {k}: {fails} / {SCENES} = {fails / SCENES:.4f} [{lo:.4f}, {hi:.4f}]")
    assert lo <= ALPHA


def test_looking_without_spending_inflates_the_rate():
    """Companion: the same looks, each tested at the full ALPHA (no spending): the interval
    lies above ALPHA — the check above can fail."""

    def naive(a: np.ndarray, b: np.ndarray) -> bool:
        return all(compare_images(a[:lk.replicates[0]], b[:lk.replicates[1]], ALPHA).passed
                   for lk in look_schedule(len(a), len(b), ALPHA))

    fails = _false_alarms(8, 27, naive)
    lo, hi = clopper_pearson(fails, SCENES)
    print(f"naive: {fails} / {SCENES} = {fails / SCENES:.4f} [{lo:.4f}, {hi:.4f}]")
    assert lo > ALPHA


def test_a_biased_input_is_rejected_before_the_last_look():
    """Companion: a 10 % bias on the test side (several times the detectable bias at the
    last look) is rejected in every scene, and before the last look in most."""
    rng = np.random.default_rng(5)
    stops = []
    for _ in range(40):
        v = sequential_compare(*synthetic_pair(rng, 16, bias=0.1), ALPHA)
        assert not v.passed
        stops.append(len(v.looks))
    assert np.median(stops) < len(look_schedule(16, 16, ALPHA))
    gross = sequential_compare(*synthetic_pair(rng, 16, bias=1.0), ALPHA)
    assert gross.stopped_early and len(gross.looks) == 1


def test_the_spending_sums_to_alpha_and_grows_with_it():
    for alpha in (1e-12, 5.9e-5, 1e-3, 0.05, 0.3):
        looks = look_schedule(16, 16, alpha)
        assert sum(lk.level for lk in looks) == pytest.approx(alpha, rel=1e-9)
        assert looks[-1].replicates == (16, 16)
        assert spent(alpha, 1.0) == alpha
    grid = np.geomspace(1e-15, P_CAP, 400)
    for k_a, k_b in ((16, 16), (8, 8), (3, 16), (16, 32)):
        taus = tuple(lk.information for lk in look_schedule(k_a, k_b, 0.05))
        inc = np.array([log_increments(float(a), taus) for a in grid])
        assert np.all(np.diff(inc, axis=0) > 0)  # nested rejection regions: p* is a p-value
    # O'Brien–Fleming keeps almost all of a small level for the last look
    assert look_schedule(16, 16, 5.9e-5)[-1].level > 0.9 * 5.9e-5


def test_looks_depend_on_the_budget_only():
    assert [lk.replicates for lk in look_schedule(16, 16, 1e-4)] == [
        (math.ceil(f * 16), math.ceil(f * 16)) for f in LOOK_FRACTIONS]
    assert [lk.replicates for lk in look_schedule(4, 4, 1e-4)] == [(4, 4)]
    with pytest.raises(ValueError):
        look_schedule(1, 16, 1e-4)


def test_batches_and_all_at_once_decide_alike_and_p_matches_the_decision():
    rng = np.random.default_rng(8)
    for bias in (0.0, 0.03, 0.2):
        a, b = synthetic_pair(rng, 16, bias)
        whole = sequential_compare(a, b, ALPHA)
        test = SequentialTest(16, 16, ALPHA, None)
        while not test.done:
            ka, kb = test.next_replicates
            test.look(a[:ka].copy(), b[:kb].copy())  # only what has arrived
        batched = test.result()
        assert [r.p_value for r in batched.looks] == [r.p_value for r in whole.looks]
        assert batched.passed == whole.passed == (whole.p_value > ALPHA)
    assert sequential_p_value([]) == 1.0
