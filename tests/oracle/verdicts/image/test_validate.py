"""`vpt validate` on the CI corpus, and the companions that show its verdict can fail: injected
bias at the image, tile and pixel level of real replicates, NaN samples, and deliberately wrong
renders (env rotated by 90 degrees, a Gaussian pixel filter on the Mitsuba side, the firefly
clamp on). Seeds are fixed (master seed 1) and never re-picked.
"""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from oracle.cli.main import main
from oracle.stats.image_test import TILE, compare_images
from oracle.verdicts.image.validate import (
    SUITE_ALPHA,
    ValidateOptions,
    corpus,
    mitsuba_replicates,
    plan_scene,
    scene_alpha,
    validate_scene,
    vulkan_replicates,
)
from tests.helpers.paths import SCENES
from tests.helpers.timeouts import VERDICT_TIMEOUT_S

ALPHA = scene_alpha(SUITE_ALPHA, len(corpus()))
pytestmark = pytest.mark.verdict  # full-budget renders: the long hang guard (helpers/timeouts)


@pytest.fixture(scope="module")
def ctx():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


@pytest.fixture(scope="module")
def cache(verdict_reference_cache) -> Path:
    return verdict_reference_cache


def test_ci_corpus_passes_with_json_and_junit(tmp_path, cache, monkeypatch, capsys):
    monkeypatch.setenv("VPT_CACHE_DIR", str(cache))
    js, junit = tmp_path / "validate.json", tmp_path / "validate.xml"
    code = main(["validate", "--json", str(js), "--junit", str(junit), "--maps",
                 str(tmp_path / "maps")])
    out = capsys.readouterr().out
    print(out)  # the per-scene figures land in the CI log
    report = json.loads(js.read_text())
    names = {s["name"] for s in report["scenes"]}
    assert names == {p.stem for p in corpus()} and len(names) >= 10
    failed = [s["name"] + ": " + "; ".join(s["failures"]) for s in report["scenes"]
              if not s["passed"]]
    assert code == 0 and not failed, failed
    suite = ET.parse(junit).getroot()
    assert suite.get("tests") == str(len(names)) and suite.get("failures") == "0"
    for s in report["scenes"]:
        v = s["verdict"]
        assert 0.0 < v["p_value"] <= 1.0 and v["rel_bias_ci"][0] <= v["rel_bias_ci"][1]
        assert s["shader_invalid"]["nan"] == 0 and s["shader_invalid"]["inf"] == 0
        assert (tmp_path / "maps" / f"{s['name']}_z.exr").is_file()


@pytest.fixture(scope="module")
def cornell(ctx, cache):
    """One scene's plan and replicates at its CI budget, shared by the injected-bias tests."""
    opts = ValidateOptions(cache_dir=cache)
    plan = plan_scene(SCENES / "cornell.json", opts, ctx)
    a = vulkan_replicates(plan.scene, plan.vulkan, plan.budget.replicates, opts, ctx).images
    b = mitsuba_replicates(plan.scene, plan.mitsuba, plan.budget.reference_replicates,
                           opts).images
    return plan, a.astype(np.float64), b.astype(np.float64)


def test_unmodified_replicates_pass(cornell):
    plan, a, b = cornell
    assert compare_images(a, b, ALPHA, plan.weights).passed


def test_a_global_bias_twice_the_detectable_is_caught(cornell):
    plan, a, b = cornell
    mdb = compare_images(a, b, ALPHA, plan.weights).rel_mdb_image
    v = compare_images(a * (1 + 2 * mdb), b, ALPHA, plan.weights)
    assert not v.passed and v.level("image").p_value <= v.level("image").per_test_level * 3


def test_a_bias_in_one_tile_is_caught_at_the_tile_level(cornell):
    plan, a, b = cornell
    v0 = compare_images(a, b, ALPHA, plan.weights)
    mdb = np.where(np.isfinite(v0.tile_rel_mdb), v0.tile_rel_mdb, np.inf)
    median = np.median(mdb[np.isfinite(mdb)])
    ty, tx = np.unravel_index(int(np.argmin(np.abs(mdb - median))), mdb.shape)  # a median tile
    biased = a.copy()
    biased[:, ty * TILE:(ty + 1) * TILE, tx * TILE:(tx + 1) * TILE] *= 1 + 2 * mdb[ty, tx]
    v = compare_images(biased, b, ALPHA, plan.weights)
    assert not v.passed and v.level("tile").worst["index"][:2] == [ty, tx]


def test_one_biased_pixel_is_caught_at_the_pixel_level(cornell):
    plan, a, b = cornell
    biased = a.copy()
    # 12 per-replicate standard deviations of both sides together (the pixel's Welch t is then
    # 12 sqrt(K) / sqrt(2) or more), whichever side's noise dominates there: one pixel, one
    # channel, invisible in any aggregate.
    sd = np.sqrt(a[:, 30, 30, 1].var(ddof=1) + b[:, 30, 30, 1].var(ddof=1))
    biased[:, 30, 30, 1] += 12 * sd
    v = compare_images(biased, b, ALPHA, plan.weights)
    assert not v.passed and v.level("pixel").worst["index"] == [30, 30, 1]
    assert v.level("image").p_value > ALPHA


def test_a_nan_in_one_replicate_fails(cornell):
    plan, a, b = cornell
    bad = a.copy()
    bad[3, 10, 10, 0] = np.nan
    v = compare_images(bad, b, ALPHA, plan.weights)
    assert not v.passed and v.nonfinite["a"] == 1


def test_env_rotated_by_90_degrees_is_detected(ctx, cache):
    opts = ValidateOptions(cache_dir=cache)
    plan = plan_scene(SCENES / "rosetta_env_ramp.json", opts, ctx)
    rotated = plan.scene
    rotated.env.rotation_y_deg += 90.0  # the Vulkan side only: Mitsuba renders from plan.scene
    a = vulkan_replicates(rotated, plan.vulkan, plan.budget.replicates, opts, ctx)
    rotated.env.rotation_y_deg -= 90.0
    b = mitsuba_replicates(plan.scene, plan.mitsuba, plan.budget.reference_replicates, opts)
    assert not compare_images(a.images, b.images, ALPHA, plan.weights).passed


def test_gaussian_pixel_filter_is_detected(ctx, tmp_path, monkeypatch):
    import reference.exporter as exporter

    original = exporter._sensor_dict

    def gaussian_sensor(scene, settings):
        d = original(scene, settings)
        d["film"]["rfilter"] = {"type": "gaussian"}
        return d

    monkeypatch.setattr(exporter, "_sensor_dict", gaussian_sensor)
    report = validate_scene(SCENES / "rosetta_card.json", ALPHA,
                            ValidateOptions(cache_dir=tmp_path), ctx)
    assert not report.passed


def test_firefly_clamp_bias_is_detected(ctx, cache):
    """The clamp trades bias for variance: at the seed's default of 10 validate must fail."""
    report = validate_scene(SCENES / "cornell.json", ALPHA,
                            ValidateOptions(cache_dir=cache, max_clamp=10.0), ctx)
    assert not report.passed and report.verdict.rel_bias < 0


def test_the_verdict_is_the_same_twice_in_one_process_and_under_cpu_load(ctx, cache):
    """A verdict must not depend on machine load or on what ran before it: the same scene
    validated twice in this process, the second time beside two busy processes, gives the same
    budgets, looks and p-values (budgets and looks are counted in samples and replicates, never
    timed)."""
    def run():
        r = validate_scene(SCENES / "rosetta_card.json", ALPHA, ValidateOptions(cache_dir=cache),
                           ctx)
        return (r.settings["vulkan"]["spp"], r.settings["mitsuba"]["spp"],
                [(lk.look.replicates, lk.p_value) for lk in r.sequential.looks])

    first = run()
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        loaded = run()
    finally:
        for b in burners:
            b.kill()
            b.wait()
    assert loaded == first


def _cli_verdict(tmp_path: Path, *args: str) -> list[tuple]:
    out = tmp_path / "v.json"
    assert main(["validate", str(SCENES / "rosetta_card.json"), *args, "--json", str(out)]) == 0
    return [(s["settings"]["vulkan"]["spp"], s["settings"]["mitsuba"]["spp"],
             [(lk["replicates"], lk["p_value"]) for lk in s["sequential"]["looks"]],
             s["verdict"]["p_value"]) for s in json.loads(out.read_text())["scenes"]]


def test_the_cli_verdict_with_budget_is_the_same_under_cpu_load(tmp_path, cache, monkeypatch):
    """The command line's path (what the corpus and report tests run), --budget included:
    --budget is nominal seconds (samples x pixels x a fixed cost), so two busy processes beside
    the second run change neither its spp nor its looks nor its p-values. Companion: another
    master seed does change the p-values, so the comparison can see a difference."""
    monkeypatch.setenv("VPT_CACHE_DIR", str(cache))
    first = _cli_verdict(tmp_path, "--budget", "0.3")
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        loaded = _cli_verdict(tmp_path, "--budget", "0.3")
    finally:
        for b in burners:
            b.kill()
            b.wait()
    assert loaded == first
    other_seed = _cli_verdict(tmp_path, "--budget", "0.3", "--seed", "2")
    assert other_seed[0][:2] == first[0][:2] and other_seed[0][3] != first[0][3]


def test_the_verdict_tests_hang_guard_is_not_a_speed_limit(request):
    """pytest-timeout's default (900 s) killed full-budget verdict tests on a loaded machine;
    tests marked ``verdict`` get the hang guard of tests/helpers/timeouts.py instead."""
    marker = request.node.get_closest_marker("timeout")
    assert marker is not None and marker.args[0] == VERDICT_TIMEOUT_S >= 4 * 900


def test_a_scene_stops_at_the_first_look_that_rejects(ctx, cache):
    """The sequential loop on a real scene: a gross defect (the Vulkan side's firefly clamp at
    0.05, far below the ramp's radiance; the replicates render as jobs from the scene file, so
    the defect goes in through the pass's options) stops at the first look, having rendered 6
    of the 16 replicates."""
    report = validate_scene(SCENES / "rosetta_env_ramp.json", ALPHA,
                            ValidateOptions(cache_dir=cache, max_clamp=0.05), ctx)
    assert not report.passed and report.sequential.stopped_early
    assert report.vulkan.replicates == report.sequential.looks[-1].look.replicates[0] < 16


def test_bad_arguments_are_input_errors(capsys):
    assert main(["validate", "--alpha", "0"]) == 2
    assert main(["validate", "no/such/scene.json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("vpt validate: error:") for line in err)


def test_the_scene_level_is_the_suites_sidak_share():
    assert ALPHA == pytest.approx(1 - (1 - SUITE_ALPHA) ** (1 / len(corpus())))
    assert replace(ValidateOptions(), alpha=0.01).alpha == 0.01


@pytest.mark.parametrize("technique", ["nee", "bsdf"])
def test_each_env_technique_alone_agrees_with_mitsuba(technique, ctx, cache):
    """Technique decomposition: light sampling alone and BRDF sampling alone are unbiased too,
    so each must pass against Mitsuba's MIS image. On env_rough each converges at the budget;
    on env_glossy (near-mirror lobes, a small sun) a single strategy is a rare-event estimator
    there, unbiased but unconverged, which no test of K replicates can tell from a bias."""
    report = validate_scene(SCENES / "env_rough.json", ALPHA,
                            ValidateOptions(cache_dir=cache, technique=technique), ctx)
    assert report.passed, report.failures


def test_techniques_differ_in_noise_and_a_broken_one_fails(ctx, cache):
    """The companion: the three estimators are not one in disguise — their replicate variance
    differs, and a broken one (light sampling weighted as if MIS were on) fails."""
    opts = {t: ValidateOptions(cache_dir=cache, technique=t) for t in ("mis", "nee", "bsdf")}
    plan = plan_scene(SCENES / "env_rough.json", opts["mis"], ctx)
    se = {}
    for t, o in opts.items():
        images = vulkan_replicates(plan.scene, plan.vulkan, plan.budget.replicates, o, ctx).images
        se[t] = float(np.sqrt(images.astype(np.float64).mean(axis=(1, 2, 3)).var(ddof=1)))
    assert len(set(se.values())) == 3, se
    from oracle.catalogues.mutation import Mutation
    from oracle.catalogues.vpt_shaders import mutated_shader_dir

    half_mis = Mutation("nee_only_keeps_mis_weight", "include/env_nee.glsl",
                        "if (!mis) w = 1.0;", "", "", ())
    with mutated_shader_dir(half_mis) as d:
        broken = validate_scene(SCENES / "env_rough.json", ALPHA,
                                ValidateOptions(cache_dir=cache, technique="nee",
                                                shader_dir=d), ctx)
    assert not broken.passed


@pytest.mark.parametrize("bounces", [1, 2, 3])
def test_path_lengths_match_mitsubas_depth(bounces, ctx, cache):
    report = validate_scene(SCENES / "cornell.json", ALPHA,
                            ValidateOptions(cache_dir=cache, max_bounces=bounces), ctx)
    assert report.passed, report.failures
    assert report.settings["mitsuba"]["max_bounces"] == bounces


def test_a_path_length_off_by_one_is_detected(ctx, tmp_path, monkeypatch):
    """The companion of the depth mapping: Mitsuba one bounce short (max_depth = B) fails.
    (Its own cache: the key does not see a patched property.)"""
    from scenes.settings import RenderSettings

    monkeypatch.setattr(RenderSettings, "max_depth", property(lambda s: s.max_bounces))
    report = validate_scene(SCENES / "cornell.json", ALPHA,
                            ValidateOptions(cache_dir=tmp_path, max_bounces=2), ctx)
    assert not report.passed


def test_pcg_sampler_agrees_with_mitsuba(ctx, cache):
    """`vpt validate --sampler pcg`: USE_PCG=1 on the Vulkan side, cornell at the CI level."""
    from scenes import load_scene
    from scenes.settings import RenderSettings
    from vulkan_pt.renderer import PassOptions
    from vulkan_pt.specialization import specialization

    report = validate_scene(SCENES / "cornell.json", ALPHA,
                            ValidateOptions(cache_dir=cache, sampler="pcg"), ctx)
    assert report.passed, report.failures
    scene, _ = load_scene(SCENES / "cornell.json")
    spec = specialization(scene, RenderSettings(width=8, height=8, spp=1),
                          PassOptions(sampler="pcg"))
    assert spec["USE_PCG"]


def test_pcg_sampler_still_detects_the_firefly_clamp(ctx, cache):
    """The companion: the same verdict under PCG fails the clamp's bias."""
    report = validate_scene(SCENES / "cornell.json", ALPHA,
                            ValidateOptions(cache_dir=cache, sampler="pcg", max_clamp=10.0), ctx)
    assert not report.passed and report.verdict.rel_bias < 0


def test_unknown_sampler_is_refused():
    with pytest.raises(SystemExit) as exc:
        main(["validate", "--sampler", "halton"])
    assert exc.value.code == 2
