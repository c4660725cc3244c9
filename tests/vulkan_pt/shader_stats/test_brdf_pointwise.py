"""Pointwise consistency of brdf_sample: pdf(returned wi) is the returned pdf, and the returned
weight is f cos / pdf (both freshly evaluated), for every sample, over the grid's materials and
incidences and 200k random ones. Bounds: pdf 1e-5 relative, weight 1e-4 relative (float32, two
compilations of the same expressions)."""

from __future__ import annotations

import pytest
from ss_helpers import mutants

from oracle.shader_checks.brdf_checks import pointwise, pointwise_cases
from vulkan_pt.harness.kernels import BrdfKernels


@pytest.fixture(scope="module")
def cases():
    return pointwise_cases()


def test_pointwise(brdf, cases, record_property):
    pdf, weight = pointwise(brdf, cases)
    record_property("worst_pdf_rel_error", pdf.worst)
    record_property("worst_weight_rel_error", weight.worst)
    print(pdf, weight, sep="\n")
    assert pdf.passed, str(pdf)
    assert weight.passed, str(weight)


@mutants("pointwise_pdf")
def test_pointwise_pdf_rejects(ctx, mutant, cases):
    pdf, _ = pointwise(BrdfKernels(ctx, mutant), cases)
    assert not pdf.passed, str(pdf)


@mutants("pointwise_weight")
def test_pointwise_weight_rejects(ctx, mutant, cases):
    _, weight = pointwise(BrdfKernels(ctx, mutant), cases)
    assert not weight.passed, str(weight)
