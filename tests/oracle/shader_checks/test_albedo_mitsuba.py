"""The GLSL BRDF's directional albedo (quadrature of brdf_eval cos) against the Mitsuba
plugin's (the mean weight of its own sampler, 200k samples per point) at the albedo points:
150 = roughness x theta x {white, orange, black dielectric; white, orange metal}. This is what
binds the two renderers' BRDFs (oracle/shader_checks/mitsuba_albedo.py: Šidák over 450 channel
tests at family level 0.01, z = 4.4, + 3e-4 relative for the quadrature)."""

from __future__ import annotations

from tests.helpers.shader_checks import companions, passes, rejects


def test_albedo_matches_mitsuba(session):
    passes(session, "albedo_mitsuba")


@companions("albedo_mitsuba")
def test_companion_rejects(ctx, check, mutant):
    rejects(ctx, mutant, check)
