"""Chi-square of BRDF direction sampling against the lobe pdfs, over the issue's grid
(oracle/shader_checks/chi2_grid.py documents the grid, the domain and the near-delta handling).
One family-wise level, 0.01, Šidák-corrected over all 185 points."""

from __future__ import annotations

import pytest

from tests.helpers.shader_checks import companions, passes, rejects


@pytest.mark.parametrize("lobe", ["diffuse", "specular", "combined"])
def test_chi2(session, lobe):
    passes(session, f"chi2_{lobe}")


@companions("chi2_diffuse", "chi2_specular", "chi2_combined")
def test_companion_rejects(ctx, check, mutant):
    rejects(ctx, mutant, check)
