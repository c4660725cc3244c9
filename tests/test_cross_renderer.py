"""Vulkan pass vs Mitsuba on the Rosetta scenes, the Cornell box and four more corpus scenes:
both images agree within their replicate noise, and deliberately wrong mappings (env rotated by
90 degrees, a Gaussian pixel filter on the Mitsuba side, the firefly clamp on) are detected by
the same check.

Check: oracle.stats.image_compare.compare — per-pixel two-sample Student t with K - 1 = 7 degrees of
freedom, Sidak-corrected over all pixels and channels, plus a per-channel aggregate z for small
coherent bias; family-wise level 1e-3 per scene. Both sides use K = 8 independent replicates
(distinct seeds); the firefly clamp is off. Seeds are fixed and never re-picked.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from oracle.stats.image_compare import compare
from reference.ground_truth import render_reference
from scenes import load_scene
from scenes.settings import RenderSettings
from vulkan_pt.renderer import PassOptions
from vulkan_pt.replicates import render_replicates

SCENES = Path(__file__).resolve().parents[1] / "scenes"
K = 8
ALPHA = 1e-3
VK_SPP = 16
MI_SPP = 64
CASES = {  # scene: (width, height)
    "rosetta_env_onehot": (64, 32),
    "rosetta_env_ramp": (64, 32),
    "rosetta_card": (64, 48),
    "cornell": (48, 48),
    "furnace": (64, 48),
    "alpha": (48, 48),  # volpath on the Mitsuba side: stochastic alpha in shadow rays
    "normal_map": (64, 48),
    "default": (48, 48),
}
# Left out: `emissive` (emitters reached only by BSDF sampling on the Vulkan side) and
# `env_glossy` (rare rejections at the near-mirror sphere's silhouette): at these budgets some
# pixels are rare-event estimators whose 8-replicate variance misses the tail, so the per-pixel
# t is not valid there (docs/notes.md); they wait for the image-level battery's tail-aware
# statistics.


@pytest.fixture(scope="module")
def vk_context():
    from vulkan_pt import _core

    return _core.Context("lavapipe", False)


def settings_for(name: str, spp: int) -> tuple:
    scene, manifest = load_scene(SCENES / f"{name}.json")
    w, h = CASES[name]
    s = RenderSettings(width=w, height=h, spp=spp, max_bounces=manifest.max_bounces,
                       seed=11, directional_lights=manifest.directional_lights)
    return scene, s


def vulkan(name: str, ctx, env_rotation: float | None = None, max_clamp: float = 0.0):
    scene, s = settings_for(name, VK_SPP)
    if env_rotation is not None:
        scene.env.rotation_y_deg += env_rotation
    return render_replicates(scene, s, K, PassOptions(max_clamp=max_clamp), context=ctx)


def mitsuba(name: str, tmp_path: Path):
    scene, s = settings_for(name, MI_SPP)
    return render_reference(scene, s, replicates=K, cache_dir=tmp_path / "cache")


def verdict(a, b):
    return compare(a.mean, a.variance_of_mean, a.replicates, b.mean, b.variance_of_mean,
                   b.replicates, alpha=ALPHA)


@pytest.mark.parametrize("name", sorted(CASES))
def test_vulkan_matches_mitsuba(name, vk_context, tmp_path):
    v = verdict(vulkan(name, vk_context), mitsuba(name, tmp_path))
    assert v.passed, str(v)


@pytest.mark.parametrize("name", ["rosetta_env_ramp", "rosetta_env_onehot"])
def test_env_rotated_by_90_degrees_is_detected(name, vk_context, tmp_path):
    v = verdict(vulkan(name, vk_context, env_rotation=90.0), mitsuba(name, tmp_path))
    assert not v.passed, str(v)


def test_gaussian_pixel_filter_is_detected(vk_context, tmp_path, monkeypatch):
    import reference.exporter as exporter

    original = exporter._sensor_dict

    def gaussian_sensor(scene, settings):
        d = original(scene, settings)
        d["film"]["rfilter"] = {"type": "gaussian"}
        return d

    monkeypatch.setattr(exporter, "_sensor_dict", gaussian_sensor)
    name = "rosetta_card"
    v = verdict(vulkan(name, vk_context), mitsuba(name, tmp_path))
    assert not v.passed, str(v)


def test_firefly_clamp_bias_is_detected(vk_context, tmp_path):
    """The firefly clamp trades bias for variance: at the seed's default of 10 the same check
    must reject the Vulkan image (measured: aggregate z about -14, max |t| 39 against 21)."""
    name = "cornell"
    v = verdict(vulkan(name, vk_context, max_clamp=10.0), mitsuba(name, tmp_path))
    assert not v.passed, str(v)
