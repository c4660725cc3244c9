"""The path tracer's random numbers through include/random.glsl (oracle/shader_checks/
sampler_checks.py): uniformity per dimension across pixels and across frames (chi-square, one
family level 0.01 per test, Šidák over its dimensions x samplers x indices), the [0, 1) range
at extreme indices and seeds, and GLSL Sobol against the host table and scipy."""

from __future__ import annotations

import pytest
from ss_helpers import mutants

from oracle.shader_checks import sampler_checks
from vulkan_pt.harness.kernels import RandomKernels


@pytest.fixture(scope="module")
def rng_kernels(ctx, shader_dir):
    return RandomKernels(ctx, shader_dir)


CHECKS = {
    "sampler_uniformity_pixels": sampler_checks.uniformity_pixels,
    "sampler_uniformity_frames": sampler_checks.uniformity_frames,
    "sampler_range": sampler_checks.value_range,
    "sobol_exact": sampler_checks.sobol_exact,
}


@pytest.mark.parametrize("name", list(CHECKS))
def test_sampler(rng_kernels, name):
    res = CHECKS[name](rng_kernels)
    print(res)
    assert res.passed, str(res)


def _rejects(ctx, mutant, name):
    res = CHECKS[name](RandomKernels(ctx, mutant))
    assert not res.passed, str(res)


@mutants("sampler_uniformity_pixels")
def test_uniformity_pixels_rejects(ctx, mutant):
    _rejects(ctx, mutant, "sampler_uniformity_pixels")


@mutants("sampler_uniformity_frames")
def test_uniformity_frames_rejects(ctx, mutant):
    _rejects(ctx, mutant, "sampler_uniformity_frames")


@mutants("sampler_range")
def test_range_rejects(ctx, mutant):
    _rejects(ctx, mutant, "sampler_range")


@mutants("sobol_exact")
def test_sobol_rejects(ctx, mutant):
    _rejects(ctx, mutant, "sobol_exact")


def test_renderer_sequence_is_uniform(rng_kernels):
    """A pixel's samples as the renderer draws them: sample index k with frame seed k0 + k."""
    res = sampler_checks.uniformity_frames(rng_kernels, sequences=("renderer",))
    print(res)
    assert res.passed, str(res)
