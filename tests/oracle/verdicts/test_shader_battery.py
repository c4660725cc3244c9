"""BatteryRun (oracle.verdicts.shader_battery): a check's stopping form fails only where the
check fails (same test, same per-test level, on part of its points or maps), passes on the
built-in shaders, and the full check after it reuses what it computed; the companions compile
their mutants under a scratch cache root, never the user's."""

from __future__ import annotations

import os

import pytest

from oracle.catalogues.vpt_shaders import BY_NAME, mutated_shader_dir
from oracle.verdicts.shader_battery import BatteryRun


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


def test_companions_compile_their_mutants_outside_the_users_cache(ctx, monkeypatch, tmp_path):
    """The mutants' kernel staging and SPIR-V go to a scratch cache root passed down to the
    kernels; the user's cache ($VPT_CACHE_DIR here) and the variable itself stay as they were."""
    from oracle.verdicts.shader_battery import run_battery

    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path))
    res = run_battery(None, ["sampler_range"], companions=True,
                      mutations=["unit_float_rounds_to_one"], context=ctx, progress=False)
    assert [r.name for r in res] == ["sampler_range_rejects[unit_float_rounds_to_one]"]
    assert res[0].passed, res[0].message
    assert not list(tmp_path.glob("kernel-stage/*")) and not list(tmp_path.glob("spirv/*"))
    assert os.environ["VPT_CACHE_DIR"] == str(tmp_path)
