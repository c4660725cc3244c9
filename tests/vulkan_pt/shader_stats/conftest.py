"""Fixtures of the shader-level statistical tests (issue 4): one Vulkan context, the kernels
over the real shader directory, the BRDF chi-square grid run once per session, and mutants.

Every statistical test has a companion parametrised over the catalogue entries
(vulkan_pt/harness/mutations.py) whose ``caught_by`` names it: it compiles a mutated copy of the
shader directory and asserts that the same check rejects it.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from oracle.shader_checks import brdf_checks
from oracle.shader_checks.chi2_grid import GridConfig, GridPoint, PointResult, full_grid, run_grid
from vulkan_pt.harness.kernels import BrdfKernels
from vulkan_pt.harness.mutations import Mutation, mutated_shader_dir

SHADER_DIR_ENV = "VPT_SHADER_DIR"


@pytest.fixture(scope="session", autouse=True)
def _session_cache(tmp_path_factory) -> Iterator[None]:
    """SPIR-V and kernel staging in a per-session directory: every mutant is a new shader
    directory, which would otherwise leave its kernels in the user's cache."""
    old = os.environ.get("VPT_CACHE_DIR")
    os.environ["VPT_CACHE_DIR"] = str(tmp_path_factory.mktemp("vpt-cache"))
    yield
    if old is None:
        os.environ.pop("VPT_CACHE_DIR", None)
    else:
        os.environ["VPT_CACHE_DIR"] = old


@pytest.fixture(scope="session")
def ctx(request):
    """The session's Vulkan context (the parent conftest's, when it provides one)."""
    try:
        return request.getfixturevalue("vk_context")
    except pytest.FixtureLookupError:
        from vulkan_pt import _core

        return _core.Context("lavapipe", False)


@pytest.fixture(scope="session")
def shader_dir() -> Path | None:
    """The shader directory under test: $VPT_SHADER_DIR (how `vpt validate --shader-dir` runs
    this battery on a user's shaders), else the built-in one."""
    d = os.environ.get(SHADER_DIR_ENV)
    return Path(d) if d else None


@pytest.fixture(scope="session")
def brdf(ctx, shader_dir) -> BrdfKernels:
    return BrdfKernels(ctx, shader_dir)


@pytest.fixture(scope="session")
def dump_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("chi2-dumps")


@pytest.fixture(scope="session")
def grid_config(dump_dir) -> GridConfig:
    return GridConfig(n_tests=len(full_grid()), dump_dir=dump_dir)


@pytest.fixture(scope="session")
def grid_results(brdf, grid_config) -> list[PointResult]:
    """The whole grid, once: chi-square, normalisation and albedo tests read it."""
    return run_grid(brdf, full_grid(), grid_config)


@pytest.fixture(scope="session")
def albedos(brdf, grid_results, grid_config) -> dict[GridPoint, np.ndarray]:
    """GLSL quadrature albedos at the albedo points, reusing the grid's where it has them."""
    known = {r.point: np.asarray(r.albedo) for r in grid_results if r.albedo is not None}
    return {p: known[p] if p in known else brdf_checks.albedo_quadrature(brdf, p, grid_config)
            for p in brdf_checks.albedo_points()}


@pytest.fixture
def mutant(mutation: Mutation) -> Iterator[Path]:
    """A shader directory with ``mutation`` applied."""
    with mutated_shader_dir(mutation) as d:
        yield d
