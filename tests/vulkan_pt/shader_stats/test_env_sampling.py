"""Environment importance sampling: the host alias table (implied pmf), and include/env.glsl's
sampler (texel and direction chi-square, pdf normalisation, pointwise pdf) on maps that are
constant, one-hot, 3x2, hot at a pole, random (rotated, scaled), all zero, and 8192 x 4096.
Family level 0.01 per test, Šidák over its maps."""

from __future__ import annotations

import time

import numpy as np
import pytest
from ss_helpers import mutants

from oracle.shader_checks import env_checks
from oracle.stats.corrections import sidak
from vulkan_pt.harness.kernels import EnvKernels, EnvTable

SAMPLES = 1_000_000
ALPHA = 0.01


MAPS = env_checks.sampling_maps()
LEVEL = sidak(ALPHA, len(MAPS))


@pytest.fixture(scope="module", params=list(MAPS))
def env_case(request, ctx, shader_dir):
    px, rot, scale, sub = MAPS[request.param]
    table = EnvTable.from_pixels(px, rot, scale)
    kernels = EnvKernels(ctx, table, shader_dir)
    samples = env_checks.draw(kernels, SAMPLES, 1)
    return request.param, table, env_checks.texel_weights(px), kernels, samples, sub


def test_alias_implied_pmf(env_case):
    _, table, weights, *_ = env_case
    res = env_checks.check_implied_pmf(table, weights)
    print(res)
    assert res.passed, str(res)


def test_alias_implied_pmf_rejects_a_corrupted_table(env_case):
    """The companion of the host-side check: a table with one bucket's q perturbed by more
    than float rounding, and one with an alias redirected, must both fail."""
    _, table, weights, *_ = env_case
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


def test_texel_chi2(env_case):
    _, table, weights, _, samples, _ = env_case
    res = env_checks.texel_chi2(samples, table, weights, LEVEL)
    print(res)
    assert res.passed, str(res)


def test_direction_chi2_and_pdf_integral(env_case):
    _, _, _, kernels, samples, sub = env_case
    res = env_checks.direction_chi2(kernels, samples, LEVEL, sub=sub)
    print(res.chi2, res.integral, sep="\n")
    assert res.chi2.passed, str(res.chi2)
    assert res.integral.passed, str(res.integral)


def test_pointwise_pdf(env_case):
    _, _, _, kernels, samples, _ = env_case
    res = env_checks.pointwise(kernels, samples)
    print(res)
    assert res.passed, str(res)


def test_env_lookup_precision(ctx, shader_dir):
    """The strict pointwise check, every direction (poles and row edges included), every map."""
    failing = []
    for name, (px, rot, scale, _) in MAPS.items():
        kernels = EnvKernels(ctx, EnvTable.from_pixels(px, rot, scale), shader_dir)
        res = env_checks.pointwise(kernels, env_checks.draw(kernels, SAMPLES, 1), strict=True)
        print(name, res)
        if not res.passed:
            failing.append(name)
    assert not failing, f"maps failing: {failing}"


# ---- companions: the mutants on the random rotated map and the pole map --------------------
def _mutant_case(ctx, mutant, name: str):
    px, rot, scale, sub = MAPS[name]
    table = EnvTable.from_pixels(px, rot, scale)
    kernels = EnvKernels(ctx, table, mutant)
    return table, env_checks.texel_weights(px), kernels, env_checks.draw(kernels, SAMPLES, 1), sub


@mutants("env_chi2_texel")
def test_texel_chi2_rejects(ctx, mutant):
    table, weights, _, samples, _ = _mutant_case(ctx, mutant, "random_rotated")
    assert not env_checks.texel_chi2(samples, table, weights, LEVEL).passed


@mutants("env_chi2_direction")
def test_direction_chi2_rejects(ctx, mutant):
    _, _, kernels, samples, sub = _mutant_case(ctx, mutant, "random_rotated")
    assert not env_checks.direction_chi2(kernels, samples, LEVEL, sub=sub).chi2.passed


@mutants("env_pdf_normalisation")
def test_pdf_integral_rejects(ctx, mutant):
    _, _, kernels, samples, sub = _mutant_case(ctx, mutant, "random_rotated")
    assert not env_checks.direction_chi2(kernels, samples, LEVEL, sub=sub).integral.passed


@mutants("env_pointwise")
def test_pointwise_pdf_rejects(ctx, mutant):
    _, _, kernels, samples, _ = _mutant_case(ctx, mutant, "random_rotated")
    assert not env_checks.pointwise(kernels, samples).passed


# ---- the all-zero map and the 8k x 4k map ------------------------------------------------------
def test_all_zero_map_switches_env_nee_off(ctx):
    """build_alias_table reports total 0 (a valid, unreachable table), and the renderer then
    compiles the pass without ENV_NEE (while a non-zero map gets it)."""
    from dataclasses import replace
    from pathlib import Path

    from scenes import load_scene
    from scenes.settings import RenderSettings
    from vulkan_pt.renderer import Renderer

    zero = np.zeros((8, 16, 3), np.float32)
    table = EnvTable.from_pixels(zero)
    assert table.total == 0.0
    assert np.all(table.pmf == 0) and np.all(np.isfinite(table.q))
    scene = load_scene(Path(__file__).resolve().parents[3] / "scenes" / "furnace.json")[0]
    assert scene.env is not None
    settings = RenderSettings(width=8, height=8, spp=1, max_bounces=1)
    features = {}
    for name, px in (("zero", zero), ("one", np.ones_like(zero))):
        s = replace(scene, env=replace(scene.env, pixels=px))
        features[name] = Renderer(s, settings, context=ctx).pipeline_info()["features"]
    assert features["zero"]["HAS_ENV"] and not features["zero"]["ENV_NEE"]
    assert features["one"]["ENV_NEE"]


@pytest.fixture(scope="module")
def huge_map():
    h, w = 4096, 8192
    rng = np.random.default_rng(5)
    px = rng.random((h, w, 3), dtype=np.float32)
    px[100:110, 2000:2010] = 5000.0  # a sun
    weights = env_checks.texel_weights(px)
    t0 = time.perf_counter()
    table = EnvTable.from_weights(weights)
    return table, weights, time.perf_counter() - t0


def test_huge_map_implied_pmf(huge_map, record_property):
    table, weights, seconds = huge_map
    record_property("alias_build_seconds_8192x4096", seconds)
    print(f"host alias table build, 8192 x 4096: {seconds:.2f} s")
    res = env_checks.check_implied_pmf(table, weights)
    print(res)
    assert res.passed, str(res)
    assert seconds < 10.0  # O(n): ~1 s on 2 cores


def test_huge_map_gpu_sampling(ctx, huge_map, shader_dir):
    """4M GLSL samples of the 33.5M-texel table, chi-square over 64 x 128-texel blocks."""
    table, weights, _ = huge_map
    samples = env_checks.draw(EnvKernels(ctx, table, shader_dir), 4_000_000, 2)
    res = env_checks.texel_chi2(samples, table, weights, ALPHA, block=(64, 128))
    print(res)
    assert res.passed, str(res)
