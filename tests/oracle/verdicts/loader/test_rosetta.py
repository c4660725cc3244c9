"""The Rosetta convention scenes: Vulkan replicates against the closed forms of
oracle/verdicts/loader/closed_forms.py (oracle/verdicts/loader/rosetta.py), at the set's level
1e-3 split by Šidák over every panel and channel; and the companions, where a biased or a wrongly
composed input must fail the same judge. The closed forms label the panels of the scenes'
layout (scenes/rosetta_parameters.py), one a cell, in its order."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from oracle.verdicts.loader import closed_forms as cf
from oracle.verdicts.loader import rosetta
from scenes.rosetta_parameters import LAYOUT
from tests.helpers.paths import SCENES


@pytest.mark.parametrize("name", list(LAYOUT))
def test_the_closed_forms_follow_the_layout(name):
    """One panel a cell, in the layout's order (the region labels are that order), and each
    panel's region is its cell."""
    panels = cf.PANELS[name]()
    assert [p.cell for p in panels] == list(LAYOUT[name])
    _, judged, region = cf.expected(name)
    for k, p in enumerate(panels):
        x0, y0, x1, y1 = (int(v) for v in p.cell.cell_rect())
        assert (region[y0:y1, x0:x1] == k).all() and judged[y0:y1, x0:x1].any(), p.name


@pytest.fixture(scope="module")
def vk():
    from vulkan_pt import _core

    return _core.Context("lavapipe", False)


@pytest.mark.parametrize("name", rosetta.SCENE_NAMES)
def test_vulkan_meets_the_closed_form(vk, name):
    verdict = rosetta.judge_scene(SCENES / f"{name}.json", context=vk)
    failed = [p.to_json() for p in verdict.panels if not p.passed]
    assert verdict.invalid_samples == 0
    assert verdict.passed, failed
    assert all(p.pixels > 300 for p in verdict.panels)  # every panel is judged somewhere


def _synthetic(name: str, k: int = 8, noise: float = 0.02, seed: int = 3) -> np.ndarray:
    """Replicates of the closed form with zero-mean noise on every pixel (a noisy render)."""
    exp, _, _ = cf.expected(name)
    rng = np.random.default_rng(seed)
    return exp[None] + rng.normal(0.0, noise, (k, *exp.shape))


def test_an_unbiased_noisy_sample_passes():
    alpha = rosetta.per_test_alpha()
    assert all(p.passed for p in rosetta.judge_images("rosetta_materials",
                                                      _synthetic("rosetta_materials"), alpha))


def test_a_small_bias_on_one_panel_fails():
    """The companion of the t-test: 3 % of the strength panel's radiance (noise sd 0.02 a
    pixel) is far beyond its detectable bias over 1024 pixels."""
    images = _synthetic("rosetta_materials")
    _, judged, region = cf.expected("rosetta_materials")
    images[:, (region == 0) & judged] *= 1.03
    verdicts = rosetta.judge_images("rosetta_materials", images, rosetta.per_test_alpha())
    assert [p.panel for p in verdicts if not p.passed] == ["strength"]


def test_the_listings_rotation_fails_the_exact_check():
    """The companion of the exact check: noiseless replicates of the texture transform the
    GLSL listing gives (R's sign flipped) disagree with the closed form on the rotated panels."""
    exp, judged, _ = cf.expected("rosetta_texture_transform")
    wrong = exp.copy()
    panels = cf.texture_transform_panels()
    for p in panels:
        if p.name in ("rotation", "example", "all"):
            flipped = p.texture_map.copy()
            flipped[0, 1], flipped[1, 0] = -flipped[0, 1], -flipped[1, 0]
            bad = replace(p, texture_map=flipped)
            out, ok = np.zeros_like(exp), np.zeros(judged.shape, bool)
            cf._textured(bad, out, ok)
            wrong[ok] = out[ok]
    verdicts = rosetta.judge_images("rosetta_texture_transform", np.stack([wrong] * 4),
                                    rosetta.per_test_alpha())
    assert {p.panel for p in verdicts if not p.passed} == {"rotation", "example", "all"}
