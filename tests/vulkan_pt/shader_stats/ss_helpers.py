"""Helpers of the shader-level tests: the test ids the mutation catalogue may name, and the
parametrisation of companions over the mutations that name them."""

from __future__ import annotations

import pytest

from vulkan_pt.harness.mutations import caught_by

# The ids the catalogue's caught_by may name: one per check in this directory.
TEST_IDS = frozenset({
    "chi2_diffuse", "chi2_specular", "chi2_combined",
    "normalisation_diffuse", "normalisation_specular", "normalisation_combined",
    "pointwise_pdf", "pointwise_weight", "albedo_mc", "albedo_bound", "albedo_mitsuba",
    "mis_weights_sum", "mis_nee_pdfs", "mis_continuation",
    "env_chi2_texel", "env_chi2_direction", "env_pdf_normalisation", "env_pointwise",
    "sampler_uniformity_pixels", "sampler_uniformity_frames", "sampler_range", "sobol_exact",
})


def mutants(test_id: str):
    """Parametrise a companion over the mutations ``test_id`` must reject."""
    assert test_id in TEST_IDS, test_id
    cases = caught_by(test_id)
    assert cases, f"no mutation in the catalogue names {test_id}"
    return pytest.mark.parametrize("mutation", cases, ids=[m.name for m in cases])
