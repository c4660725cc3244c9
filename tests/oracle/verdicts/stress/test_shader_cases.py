"""The stress cases `vpt validate --shader-dir` runs
(oracle.verdicts.stress.shader_cases.run_shader_cases): the extremes no validate scene reaches, on
the
directory under test. The built-in shaders pass; shadow rays stopped at 50 units (no validate
scene but far_shadow is larger) fail the 1e5 scale case."""

from __future__ import annotations

from pathlib import Path

import pytest

from oracle.catalogues.vpt_lights import LIGHT_MUTATIONS
from oracle.catalogues.vpt_shaders import mutated_shader_dir
from oracle.verdicts.stress.cases import CASES
from oracle.verdicts.stress.shader_cases import (
    SHADER_INDEPENDENT,
    run_shader_cases,
    shader_sensitive_cases,
)

SHADOW_CUT = next(m for m in LIGHT_MUTATIONS if m.name == "shadow_ray_cut_at_50")


def test_the_subset_is_every_case_a_shader_can_break() -> None:
    names = {c.name for c in shader_sensitive_cases()}
    assert SHADER_INDEPENDENT <= {c.name for c in CASES}  # no stale name
    assert names == {c.name for c in CASES
                     if c.name not in SHADER_INDEPENDENT and not c.expected_failure}
    assert {c.name for c in CASES if c.group == "scale"} <= names
    assert [c.name for c in shader_sensitive_cases(("scale_1e5",))] == ["scale_1e5"]
    with pytest.raises(ValueError, match="firefly_clamp_1e-3"):
        shader_sensitive_cases(("firefly_clamp_1e-3",))


@pytest.mark.stress
def test_a_short_shadow_ray_fails_the_far_scale_case(tmp_path: Path) -> None:
    from vulkan_pt.renderer import open_context

    context = open_context("lavapipe")
    cache = tmp_path / "cache"
    clean = run_shader_cases(None, context, tmp_path / "clean", cache_dir=cache,
                             names=("scale_1e5",))
    assert [o.passed for o in clean] == [True], clean[0].failures
    with mutated_shader_dir(SHADOW_CUT) as shaders:
        cut = run_shader_cases(shaders, context, tmp_path / "cut", cache_dir=cache,
                               names=("scale_1e5",), fail_fast=True)
    assert len(cut) == 1 and not cut[0].passed
    assert min(cut[0].p_values.values()) <= cut[0].alpha
