"""The cross-device check: the pass on device A against the pass on device B, a sequential
Welch A/B per scene at the scene's level. Only lavapipe is here, so A/A (lavapipe,lavapipe,
independent seeds) must pass, and its companion — side B with the firefly clamp far below the
scene's radiance, a deliberately biased pass — must fail. Master seed 1, tiny budget."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from oracle.cli.main import main
from oracle.stats.levels import LEVELS
from oracle.verdicts.image.cross_device import compare_devices
from oracle.verdicts.image.validate import ValidateOptions, corpus, scene_alpha
from tests.helpers.executor import small_manifest

ALPHA = scene_alpha(LEVELS["image"].alpha, len(corpus()))  # a corpus scene's share


def test_lavapipe_against_itself_agrees(tmp_path, capsys):
    js = tmp_path / "devices.json"
    code = main(["validate", "--compare-devices", "lavapipe,lavapipe", "--json", str(js),
                 str(small_manifest(tmp_path, spp=16, replicates=12, reference_replicates=12))])
    out = capsys.readouterr().out
    print(out)
    report = json.loads(js.read_text())
    (scene,) = report["scenes"]
    assert code == 0 and report["passed"] and scene["passed"]
    assert scene["p_value"] > ALPHA and 0 < scene["rel_detectable_difference"] < 0.1
    assert scene["settings"]["seed_b"] != report["seed"]  # independent sides
    assert "SAME two_suns" in out and "detectable" in out


def test_a_biased_side_b_is_found_different(tmp_path):
    from vulkan_pt.renderer import open_context

    scene = small_manifest(tmp_path, spp=16, replicates=12, reference_replicates=12)
    opts = ValidateOptions()
    side_a = opts.engine_config()
    side_b = replace(side_a, max_clamp=0.05)  # clamps most of the lit floor's samples
    (r,) = compare_devices([scene], ALPHA, opts, {"lavapipe": open_context("lavapipe")},
                           side_a, side_b)
    assert not r.passed and r.verdict.p_value <= ALPHA
    assert r.verdict.rel_bias > 0  # A (unclamped) is brighter than the clamped B


def test_a_device_pair_is_two_known_devices(capsys):
    with pytest.raises(SystemExit) as info:
        main(["validate", "--compare-devices", "lavapipe,nvidia"])
    assert info.value.code == 2 and "lavapipe,nvidia" in capsys.readouterr().err
