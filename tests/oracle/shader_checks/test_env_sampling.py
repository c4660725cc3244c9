"""Environment importance sampling: the host alias table (implied pmf), and include/env.glsl's
sampler (texel and direction chi-square, pdf normalisation, pointwise pdf) on maps that are
constant, one-hot, 3x2, hot at a pole, random (rotated, scaled), all zero, and 8192 x 4096
(oracle/shader_checks/registry.py's env group). Family level 0.01 per test, Šidák over its
maps; the companions judge each mutant on the random rotated map."""

from __future__ import annotations

import numpy as np
import pytest

from oracle.shader_checks import env_checks
from tests.helpers.shader_checks import companions, passes, rejects
from vulkan_pt.harness.kernels import EnvTable

MAPS = env_checks.sampling_maps()


def test_alias_implied_pmf(session):
    passes(session, "alias_pmf")


@pytest.mark.parametrize("name", list(MAPS))
def test_alias_implied_pmf_rejects_a_corrupted_table(name):
    """The companion of the host-side check: a table with one bucket's q perturbed by more
    than float rounding, and one with an alias redirected, must both fail."""
    px, rot, scale, _ = MAPS[name]
    table = EnvTable.from_pixels(px, rot, scale)
    weights = env_checks.texel_weights(px)
    q = table.q.copy()
    i = int(np.argmin(np.abs(q - 0.5)))  # the most fractional q (0 or 1 for a one-hot map)
    q[i] = np.float32(q[i] * 0.999 if 0 < q[i] < 1 else (0.999 if q[i] == 1 else 0.01))
    alias_q = table.alias.copy()
    if alias_q[i] == i:  # a self-aliased bucket (uniform tables) would get the mass back
        alias_q[i] = (i + 1) % len(alias_q)
    bad_q = EnvTable(table.rgb, table.width, table.height, q, alias_q, table.pmf, table.total)
    assert not env_checks.check_implied_pmf(bad_q, weights).passed
    alias = table.alias.copy()
    q_a = table.q.copy()
    j = int(np.argmin(q_a))  # the bucket giving most of itself away
    if q_a[j] == 1.0:  # a uniform table gives nothing away: make bucket j give half of itself
        q_a[j] = np.float32(0.5)
    alias[j] = (alias[j] + 1) % len(alias)
    bad_a = EnvTable(table.rgb, table.width, table.height, q_a, alias, table.pmf, table.total)
    assert not env_checks.check_implied_pmf(bad_a, weights).passed


def test_texel_chi2(session):
    passes(session, "env_chi2_texel")


def test_direction_chi2_and_pdf_integral(session):
    passes(session, "env_chi2_direction")
    passes(session, "env_pdf_normalisation")


def test_pointwise_pdf(session):
    passes(session, "env_pointwise")


def test_env_lookup_precision(session):
    """The strict pointwise check, every direction (poles and row edges included), every map."""
    passes(session, "env_lookup_precision")


# ---- the all-zero map and the 8k x 4k map ------------------------------------------------------
def test_all_zero_map_switches_env_nee_off(ctx):
    """build_alias_table reports total 0 (a valid, unreachable table), and the renderer then
    compiles the pass without ENV_NEE (while a non-zero map gets it)."""
    from dataclasses import replace

    from scenes import CORPUS_DIR, load_scene
    from scenes.settings import RenderSettings
    from vulkan_pt.renderer import Renderer

    zero = np.zeros((8, 16, 3), np.float32)
    table = EnvTable.from_pixels(zero)
    assert table.total == 0.0
    assert np.all(table.pmf == 0) and np.all(np.isfinite(table.q))
    scene = load_scene(CORPUS_DIR / "furnace.json")[0]
    assert scene.env is not None
    settings = RenderSettings(width=8, height=8, spp=1, max_bounces=1)
    features = {}
    for name, px in (("zero", zero), ("one", np.ones_like(zero))):
        s = replace(scene, env=replace(scene.env, pixels=px))
        features[name] = Renderer(s, settings, context=ctx).pipeline_info()["features"]
    assert features["zero"]["HAS_ENV"] and not features["zero"]["ENV_NEE"]
    assert features["one"]["ENV_NEE"]


def test_huge_map_implied_pmf(session, record_property):
    seconds = session.huge_map[2]
    record_property("alias_build_seconds_8192x4096", seconds)
    passes(session, "env_huge_alias_pmf")
    assert seconds < 10.0  # O(n): ~1 s on 2 cores


def test_huge_map_gpu_sampling(session):
    """4M GLSL samples of the 33.5M-texel table, chi-square over 64 x 128-texel blocks."""
    passes(session, "env_huge_chi2_texel")


@companions("env_chi2_texel", "env_chi2_direction", "env_pdf_normalisation", "env_pointwise")
def test_companion_rejects(ctx, check, mutant):
    rejects(ctx, mutant, check)
