"""BatteryRun (oracle.verdicts.shader_battery): a check's stopping form fails only where the
check fails (same test, same per-test level, on part of its points or maps), passes on the
built-in shaders, and the full check after it reuses what it computed."""

from __future__ import annotations

import pytest

from oracle.verdicts.shader_battery import BatteryRun
from vulkan_pt.harness.mutations import BY_NAME, mutated_shader_dir


@pytest.fixture(scope="module")
def ctx():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


def test_a_failing_stopping_form_is_a_failing_check(ctx, monkeypatch, tmp_path):
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path))
    with mutated_shader_dir(BY_NAME["env_u_half_texel"]) as shaders:
        run = BatteryRun(shaders, ctx)
        fast = run.decisive("env_chi2_direction")
        assert fast.decisive and not fast.passed and fast.p_value <= fast.level
        full = run.full(["env_chi2_direction"], progress=False)
    assert [t.passed for t in full] == [False]
    assert full[0].p_value <= fast.p_value  # the companion map is one of the full check's maps


def test_stopping_forms_pass_on_the_built_in_shaders(ctx):
    run = BatteryRun(None, ctx)
    for name in ("env_chi2_direction", "sampler_range", "mis_weights_sum"):
        assert run.decisive(name).passed, name
