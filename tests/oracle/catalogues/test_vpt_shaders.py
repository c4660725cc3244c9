"""The shader-level catalogue (oracle/catalogues/vpt_shaders.py): every mutation applies to the
current shaders (its find text occurs exactly once), still compiles into every kernel, changes
the SPIR-V of some kernel, and names only checks that exist; every check with a companion is
named by at least one mutation."""

from __future__ import annotations

import pytest

from oracle.catalogues.mutation import MutationError, apply
from oracle.catalogues.vpt_shaders import MUTATIONS, mutated_shader_dir
from oracle.shader_checks.registry import COMPANION_IDS
from vulkan_pt.harness.kernels import compile_kernel

KERNELS = ("brdf", "env", "random", "mis", "shading_mis")


def test_names_are_unique_and_checks_exist():
    names = [m.name for m in MUTATIONS]
    assert len(names) == len(set(names))
    named = {t for m in MUTATIONS for t in m.caught_by}
    assert named <= COMPANION_IDS, named - COMPANION_IDS
    assert COMPANION_IDS <= named, f"checks without a mutation: {COMPANION_IDS - named}"


@pytest.fixture(scope="module")
def baseline():
    return {k: compile_kernel(k) for k in KERNELS}


@pytest.mark.parametrize("mutation", MUTATIONS, ids=[m.name for m in MUTATIONS])
def test_mutation_applies_and_compiles(mutation, baseline):
    with mutated_shader_dir(mutation) as d:
        spirv = {k: compile_kernel(k, d) for k in KERNELS}
    assert any(spirv[k] != baseline[k] for k in KERNELS), "the mutation changes no kernel"


def test_a_stale_find_text_fails_loudly(tmp_path):
    m = MUTATIONS[0]
    with mutated_shader_dir(m) as d:
        with pytest.raises(MutationError, match="exactly once"):
            apply(m, d)  # already applied: the find text is gone
