"""Pointwise consistency of brdf_sample: pdf(returned wi) is the returned pdf, and the returned
weight is f cos / pdf (both freshly evaluated), for every sample, over the grid's materials and
incidences and 200k random ones. Bounds: pdf 1e-5 relative, weight 1e-4 relative (float32, two
compilations of the same expressions)."""

from __future__ import annotations

from tests.helpers.shader_checks import companions, passes, rejects, run


def test_pointwise(session, record_property):
    record_property("worst_pdf_rel_error", run(session, "pointwise_pdf").worst)
    record_property("worst_weight_rel_error", run(session, "pointwise_weight").worst)
    passes(session, "pointwise_pdf")
    passes(session, "pointwise_weight")


@companions("pointwise_pdf", "pointwise_weight")
def test_companion_rejects(ctx, check, mutant):
    rejects(ctx, mutant, check)
