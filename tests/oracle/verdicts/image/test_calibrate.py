"""The small A/A run CI keeps (the full calibration is `vpt calibrate`, figures in
docs/validation.md): the image verdict run Vulkan against Vulkan and Mitsuba against Mitsuba with
disjoint master seeds on two cheap corpus scenes. Raw image and tile p-values must look uniform,
family p-values must never be anti-conservative, and no scene may raise a false alarm at its
level. The companion feeds the same uniformity check a 2 % bias and sees it fail."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy import stats

from oracle.stats.image_test import compare_images
from oracle.stats.levels import LEVELS
from oracle.verdicts.image.calibrate import calibrate_scene, clopper_pearson, uniformity
from oracle.verdicts.image.validate import (
    SUITE_ALPHA,
    ValidateOptions,
    corpus,
    plan_scene,
    scene_alpha,
    vulkan_replicates,
)
from tests.helpers.paths import SCENES

KS_LEVEL = LEVELS["calibration_ks"].alpha  # what `vpt calibrate` judges at
PAIRS = 3
CHEAP = ("rosetta_card", "furnace")


@pytest.fixture(scope="module")
def ctx():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


@pytest.fixture(scope="module")
def calibrations(ctx, tmp_path_factory):
    opts = ValidateOptions(cache_dir=tmp_path_factory.mktemp("cache"), use_cache=False)
    n = len(corpus())
    return [calibrate_scene(SCENES / f"{s}.json", r, PAIRS, opts, ctx, n)
            for s in CHEAP for r in ("vulkan", "mitsuba")]


def test_aa_p_values_look_uniform_and_raise_no_false_alarm(calibrations):
    image = [p for c in calibrations for p in c.image_p]
    tiles = [p for c in calibrations for p in c.tile_p]
    family = [p for c in calibrations for p in c.scene_p]
    print(f"A/A: {len(image)} image, {len(tiles)} tile p-values; "
          f"KS {uniformity(image, 'two-sided')['ks_p']:.3g} / "
          f"{uniformity(tiles, 'two-sided')['ks_p']:.3g}")
    assert uniformity(image, "two-sided")["ks_p"] > KS_LEVEL
    assert uniformity(tiles, "two-sided")["ks_p"] > KS_LEVEL
    assert uniformity(family, "greater")["ks_p"] > KS_LEVEL
    assert all(c.false_alarms == 0 for c in calibrations)
    assert all(c.alpha == scene_alpha(SUITE_ALPHA, len(corpus())) for c in calibrations)


def test_the_uniformity_check_fails_on_a_biased_pair(ctx, tmp_path):
    """Companion: the same check on tile p-values of Vulkan A/B pairs where B is 2 % brighter
    (a bias of about 3x the median tile's detectable bias on furnace) must reject."""
    opts = ValidateOptions(cache_dir=tmp_path)
    plan = plan_scene(SCENES / "furnace.json", opts, ctx)
    tiles = []
    for i in range(2):
        a, b = (vulkan_replicates(plan.scene, replace(plan.vulkan, seed=900 + 2 * i + j),
                                  plan.budget.replicates, opts, ctx).images for j in (0, 1))
        v = compare_images(a, b * 1.02, 1e-3, plan.weights)
        tiles.extend(v.tile_p[v.tile_noisy].tolist())
    assert uniformity(tiles, "two-sided")["ks_p"] < KS_LEVEL


def test_clopper_pearson_interval():
    lo, hi = clopper_pearson(0, 20)
    assert lo == 0.0 and hi == pytest.approx(0.1684, abs=1e-3)  # the 'rule of three' region
    assert stats.binom.cdf(0, 20, hi) == pytest.approx(0.025, rel=1e-3)
    lo, hi = clopper_pearson(5, 10)
    assert lo < 0.5 < hi and hi - lo == pytest.approx(2 * (0.5 - lo))
    assert np.isclose(clopper_pearson(20, 20)[1], 1.0)
