"""The Rosetta convention scenes judged against their closed forms (closed_forms.py beside it),
not against Mitsuba: both renderers read a scene through one loader, so a convention it gets
wrong renders alike on both sides, and only an answer neither computes can see it.

Each panel of a scene is judged two ways on the Vulkan replicates (independent seeds):

- **exact**: a judged pixel whose replicates all agree (no sampling noise: a panel's interior,
  where every sample sees the same emission) must equal the closed form to ``EXACT_TOLERANCE``,
  float32 rounding of radiance up to a few units;
- **one-sample t**: per channel, the replicates' mean difference from the closed form over the
  panel's judged pixels (the noisy ones are edge pixels whose coverage the box filter samples)
  is tested against 0 with Student's t on K - 1 degrees of freedom, at the panel's Šidák share
  of the set's level.

A panel fails if either does. NaN / Inf / negative samples are counted; any is a failure.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import t as student_t

from oracle.stats.corrections import sidak
from oracle.stats.levels import LEVELS
from oracle.verdicts.loader import closed_forms as cf

EXACT_TOLERANCE = 1e-5  # absolute, linear radiance; measured worst 4.8e-7 (rosetta_materials)
REPLICATES = 8
SPP = 16
SCENE_NAMES = tuple(cf.PANELS)
CHANNELS = 3


@dataclass
class PanelVerdict:
    scene: str
    panel: str
    convention: str
    passed: bool
    pixels: int  # judged pixels
    exact_mismatches: int  # noiseless pixels off the closed form
    worst_error: float  # largest |mean - expected| over the judged pixels
    p_value: float  # smallest over the channels (1 where every replicate is identical)
    alpha: float  # per test

    def to_json(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class SceneVerdict:
    scene: str
    passed: bool
    panels: list[PanelVerdict] = field(default_factory=list)
    invalid_samples: int = 0  # NaN + Inf + negative, counted in the shader
    seconds: float = 0.0


def tests_per_scene() -> int:
    return max(len(f()) for f in cf.PANELS.values()) * CHANNELS


def per_test_alpha(set_alpha: float = LEVELS["rosetta"].alpha,
                   scenes: int = len(SCENE_NAMES)) -> float:
    return sidak(set_alpha, scenes * tests_per_scene())


def judge_images(name: str, images: np.ndarray, alpha: float) -> list[PanelVerdict]:
    """Judge K replicate images (K, H, W, 3) of scene ``name`` against its closed form."""
    images = np.asarray(images, dtype=np.float64)
    if images.ndim != 4 or images.shape[0] < 2:
        raise ValueError("a one-sample test needs (K >= 2, H, W, 3) replicate images")
    expected, judged, region = cf.expected(name)
    if images.shape[1:] != expected.shape:
        raise ValueError(f"{name}: images are {images.shape[1:]}, the closed form "
                         f"{expected.shape}")
    k = images.shape[0]
    mean = images.mean(axis=0)
    noiseless = np.all(images == images[:1], axis=0).all(axis=-1)
    error = np.abs(mean - expected).max(axis=-1)
    verdicts = []
    for index, panel in enumerate(cf.PANELS[name]()):
        sel = judged & (region == index)
        exact_bad = int(np.sum(sel & noiseless & (error > EXACT_TOLERANCE)))
        diff = (images[:, sel, :] - expected[sel][None]).mean(axis=1)  # (K, 3)
        p_min = 1.0
        for c in range(CHANNELS):
            d = diff[:, c]
            sd = float(d.std(ddof=1))
            if sd == 0.0:  # every replicate alike: the exact check decides
                if abs(float(d.mean())) > EXACT_TOLERANCE:
                    p_min = 0.0
                continue
            t = float(d.mean()) / (sd / math.sqrt(k))
            p_min = min(p_min, float(2.0 * student_t.sf(abs(t), k - 1)))
        verdicts.append(PanelVerdict(
            scene=name, panel=panel.name, convention=panel.convention,
            passed=exact_bad == 0 and p_min > alpha, pixels=int(sel.sum()),
            exact_mismatches=exact_bad, worst_error=float(error[sel].max(initial=0.0)),
            p_value=p_min, alpha=alpha))
    return verdicts


def judge_scene(manifest: Path, alpha: float | None = None, replicates: int = REPLICATES,
                spp: int = SPP, context: Any = None, seed: int = 1) -> SceneVerdict:
    """Render ``replicates`` Vulkan replicates of a Rosetta scene at its closed form's size."""
    from scenes import load_scene
    from scenes.settings import RenderSettings
    from vulkan_pt.replicates import render_replicates

    name = Path(manifest).stem
    alpha = per_test_alpha() if alpha is None else alpha
    scene, man = load_scene(manifest)
    settings = RenderSettings(width=cf.WIDTH, height=cf.HEIGHT, spp=spp,
                              max_bounces=man.max_bounces, seed=seed,
                              directional_lights=man.directional_lights)
    start = time.perf_counter()
    result = render_replicates(scene, settings, replicates, context=context, keep_images=True)
    stats = result.info["stats"]
    invalid = sum(int(stats.get(f"{k}_samples", 0)) for k in ("nan", "inf", "negative"))
    panels = judge_images(name, np.asarray(result.images), alpha)
    return SceneVerdict(scene=name, passed=invalid == 0 and all(p.passed for p in panels),
                        panels=panels, invalid_samples=invalid,
                        seconds=time.perf_counter() - start)
