"""Fixtures of the shader-level statistical tests: one Vulkan context, one ShaderSession over the
shader directory (the grid, maps and shading points computed once for all tests), and mutants.
The checks themselves are library code (oracle/shader_checks/registry.py); these tests call them
and assert.

Every statistical test has a companion parametrised over the catalogue entries
(oracle/catalogues/vpt_shaders.py) whose ``caught_by`` names it: it compiles a mutated copy of the
shader directory and asserts that the same check rejects it.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from oracle.catalogues.mutation import Mutation
from oracle.catalogues.vpt_shaders import mutated_shader_dir
from oracle.shader_checks.session import ShaderSession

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
def session(ctx, shader_dir, tmp_path_factory) -> ShaderSession:
    """What the checks share, computed once; failing chi-square points dump their tables."""
    return ShaderSession(ctx, shader_dir, dump_dir=tmp_path_factory.mktemp("chi2-dumps"))


@pytest.fixture
def mutant(mutation: Mutation) -> Iterator[Path]:
    """A shader directory with ``mutation`` applied."""
    with mutated_shader_dir(mutation) as d:
        yield d
