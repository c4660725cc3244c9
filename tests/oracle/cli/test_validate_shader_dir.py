"""`vpt validate --shader-dir DIR`: the image level, the shader battery and the stress cases a
shader change can break, one exit code; with --fail-fast the battery's stopping forms run in
the measured order (oracle/verdicts/order/check_order.json), interleaved with the scenes, and the
run stops at the first failure. Mutants from the catalogue; references in the session's
verdict cache."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from oracle.catalogues.vpt_lights import LIGHT_MUTATIONS
from oracle.catalogues.vpt_shaders import BY_NAME, mutated_shader_dir
from oracle.cli.main import main

SCENES = Path(__file__).resolve().parents[3] / "scenes"
ROUNDING = BY_NAME["unit_float_rounds_to_one"]  # caught by sampler_range alone
SHADOW_CUT = next(m for m in LIGHT_MUTATIONS if m.name == "shadow_ray_cut_at_50")
pytestmark = pytest.mark.verdict  # renders and a battery: the long hang guard


@pytest.fixture(autouse=True)
def _cache(verdict_reference_cache, monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(verdict_reference_cache))


def _run(tmp_path: Path, *args: str) -> tuple[int, dict]:
    out = tmp_path / "v.json"
    code = main(["validate", *args, "--json", str(out)])
    return code, json.loads(out.read_text())


def test_fail_fast_stops_at_the_first_failing_stopping_form(tmp_path, capsys):
    """gltf_encodings catches no catalogue defect, so the sampler checks that do come first;
    the first to fail ends the run: no scene, no full battery, no stress case."""
    with mutated_shader_dir(ROUNDING) as shaders:
        code, v = _run(tmp_path, str(SCENES / "gltf_encodings.json"), "--shader-dir",
                       str(shaders), "--shader-checks", "sampler", "--fail-fast")
    assert code == 1 and not v["passed"]
    decisive = v["shader_checks_decisive"]
    assert decisive[-1]["name"] == "sampler_range" and not decisive[-1]["passed"]
    assert all(t["passed"] for t in decisive[:-1])
    assert v["scenes"] == [] and v["not_run"] == ["gltf_encodings"]
    assert v["shader_checks"] == [] and v["stress_cases"] == []
    assert "--fail-fast: stopped at sampler_range" in capsys.readouterr().out


def test_without_fail_fast_everything_asked_for_is_judged(tmp_path):
    """The scene runs although the battery fails; --no-stress-cases leaves the stress cases."""
    with mutated_shader_dir(ROUNDING) as shaders:
        code, v = _run(tmp_path, str(SCENES / "gltf_encodings.json"), "--shader-dir",
                       str(shaders), "--shader-checks", "sampler_range", "--no-stress-cases")
    assert code == 1 and [s["passed"] for s in v["scenes"]] == [True]
    assert [(t["name"], t["passed"]) for t in v["shader_checks"]] == [("sampler_range", False)]
    assert v["shader_checks_decisive"] == [] and v["stress_cases"] == []


@pytest.mark.stress
def test_the_stress_cases_catch_what_the_scenes_and_the_battery_pass(tmp_path, capsys):
    """Shadow rays cut at 50 units pass rosetta_card and the sampler check; the stress cases
    (after both) fail it on the 1e5 scale case, and --fail-fast stops there."""
    with mutated_shader_dir(SHADOW_CUT) as shaders:
        code, v = _run(tmp_path, str(SCENES / "rosetta_card.json"), "--shader-dir",
                       str(shaders), "--shader-checks", "sampler_range", "--fail-fast")
    assert code == 1
    assert all(s["passed"] for s in v["scenes"]) and all(t["passed"] for t in v["shader_checks"])
    last = v["stress_cases"][-1]
    assert last["name"] == "scale_1e5" and not last["passed"]
    assert all(o["passed"] for o in v["stress_cases"][:-1])
    assert v["stress_alpha"] == pytest.approx(1e-3)
    assert "FAIL stress case scale_1e5" in capsys.readouterr().out
