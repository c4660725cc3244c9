"""`vpt references`: --build renders exactly the Mitsuba entries `vpt validate` looks up (after it,
a validate run of the scene is a cache hit and renders nothing on the Mitsuba side; without it,
the same run renders them), skips what is cached, and --list tells which are."""

from __future__ import annotations

import json

import pytest

import reference.ground_truth as ground_truth
from oracle.cli.main import main
from tests.helpers.paths import SCENES

SCENE = SCENES / "far_shadow.json"  # 32x24: its references render in about a second


class MitsubaRenderedError(AssertionError):
    """Raised where a test forbids rendering a Mitsuba replicate."""


def _forbid_mitsuba(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every Mitsuba replicate (pilot, reference jobs, any engine path) renders through here."""

    def refuse(*_args, **_kwargs):
        raise MitsubaRenderedError("a Mitsuba replicate was rendered")

    monkeypatch.setattr(ground_truth, "_render_replicate", refuse)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "vpt-cache"))
    return tmp_path / "vpt-cache" / "reference"


def test_build_then_validate_renders_nothing_on_the_mitsuba_side(cache, tmp_path, monkeypatch,
                                                                 capsys):
    assert main(["references", "--build", str(SCENE)]) == 0
    out = capsys.readouterr().out
    assert out.count("built   far_shadow") == 2  # the pilot's and the test's reference
    assert len(list(cache.glob("*.npz"))) == 2

    _forbid_mitsuba(monkeypatch)
    js = tmp_path / "validate.json"
    code = main(["validate", str(SCENE), "--json", str(js)])
    report = json.loads(js.read_text())["scenes"][0]
    assert code in (0, 1)  # the verdict is not this test's business
    assert report["mitsuba_cache_hit"] and report["seconds"]["mitsuba"] < 1.0


def test_without_the_build_validate_renders_mitsuba(cache, tmp_path, monkeypatch):
    """The companion: the guard above does catch a run that renders references."""
    _forbid_mitsuba(monkeypatch)
    with pytest.raises(MitsubaRenderedError):
        main(["validate", str(SCENE), "--json", str(tmp_path / "validate.json")])


def test_build_skips_what_is_cached_and_list_shows_it(cache, capsys):
    assert main(["references", "--list", str(SCENE)]) == 0
    assert "0 of 2 reference(s) cached" in capsys.readouterr().out
    assert main(["references", "--build", str(SCENE)]) == 0
    capsys.readouterr()
    assert main(["references", "--build", str(SCENE)]) == 0
    again = capsys.readouterr().out
    assert "built 0 reference(s)" in again and "2 already cached" in again
    assert main(["references", "--list", str(SCENE)]) == 0
    listed = capsys.readouterr().out
    assert "2 of 2 reference(s) cached" in listed and "missing" not in listed


def test_bad_input_is_one_line_and_exit_2(cache, tmp_path, capsys):
    assert main(["references", "--build", str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert "scene file not found" in err and len(err.splitlines()) == 1
    with pytest.raises(SystemExit) as stop:
        main(["references", str(SCENE)])  # neither --build nor --list
    assert stop.value.code == 2


def test_help(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["references", "--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    assert "--build" in text and "--list" in text and "VPT_CACHE_DIR" in text
