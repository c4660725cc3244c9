"""MIS: the power heuristic, and the closest-hit's env NEE, BRDF continuation and the miss
shader's MIS, called in a compute kernel through the include functions the stages call
(vulkan_pt/harness/glsl/shading_mis.comp) and checked against fresh evaluations of the light and
BRDF pdfs at 200k random shading points (oracle/shader_checks/mis_checks.py)."""

from __future__ import annotations

from tests.helpers.shader_checks import companions, passes, rejects


def test_weights_sum_to_one(session):
    passes(session, "mis_weights_sum")


def test_nee_uses_fresh_pdfs(session):
    passes(session, "mis_nee_pdfs")


def test_env_hit_uses_the_combined_pdf(session):
    passes(session, "mis_continuation")


def test_mis_strict_near_poles_and_row_edges(session):
    passes(session, "mis_strict")


@companions("mis_weights_sum", "mis_nee_pdfs", "mis_continuation")
def test_companion_rejects(ctx, check, mutant):
    rejects(ctx, mutant, check)
