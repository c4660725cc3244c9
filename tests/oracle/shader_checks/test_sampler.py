"""The path tracer's random numbers through include/random.glsl (oracle/shader_checks/
sampler_checks.py): uniformity per dimension across pixels and across frames (chi-square, one
family level 0.01 per test, Šidák over its dimensions x samplers x indices), the [0, 1) range
at extreme indices and seeds, and GLSL Sobol against the host table and scipy."""

from __future__ import annotations

import pytest

from tests.helpers.shader_checks import companions, passes, rejects

CHECKS = ("sampler_uniformity_pixels", "sampler_uniformity_frames", "sampler_range",
          "sobol_exact")


@pytest.mark.parametrize("name", CHECKS)
def test_sampler(session, name):
    passes(session, name)


def test_renderer_sequence_is_uniform(session):
    """A pixel's samples as the renderer draws them: sample index k with frame seed k0 + k."""
    passes(session, "sampler_renderer_sequence")


@companions(*CHECKS)
def test_companion_rejects(ctx, check, mutant):
    rejects(ctx, mutant, check)
