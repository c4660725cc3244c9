"""Integrals of the BRDF: each lobe's pdf integrates to 1 with the rejected mass counted; the
sampler's Monte Carlo albedo (mean weight) agrees with the quadrature albedo; the albedo obeys
the energy bound the model guarantees (oracle/shader_checks/brdf_checks.py)."""

from __future__ import annotations

import pytest

from tests.helpers.shader_checks import companions, passes, rejects

LOBES = ("diffuse", "specular", "combined")


@pytest.mark.parametrize("lobe", LOBES)
def test_normalisation(session, lobe):
    passes(session, f"normalisation_{lobe}")


def test_albedo_mc(session):
    passes(session, "albedo_mc")


def test_albedo_bound(session):
    passes(session, "albedo_bound")


@companions(*(f"normalisation_{lobe}" for lobe in LOBES), "albedo_mc", "albedo_bound")
def test_companion_rejects(ctx, check, mutant):
    rejects(ctx, mutant, check)
