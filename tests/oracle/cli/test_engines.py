"""`vpt validate --engine`: the built-in pass and the file engine give the same verdicts (the files
written by the pass itself, through `vpt export-corpus --render vpt`, judged again: identical
p-values at every look); the file engine and a third-party engine catch a bias (the verdict can
fail through the seam); a scene an engine cannot render is skipped with its reason."""

from __future__ import annotations

import json
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from engines import files, registry
from oracle.cli.main import main
from scenes import CORPUS_DIR
from vpt_common.exr import read_exr, write_exr

pytestmark = pytest.mark.verdict
SCENES = [CORPUS_DIR / "env_rough.json", CORPUS_DIR / "far_shadow.json",
          CORPUS_DIR / "rosetta_card.json"]


@pytest.fixture
def cache(verdict_reference_cache, monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(verdict_reference_cache))


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The pass's own replicates of every request, in the file layout (written once)."""
    root = tmp_path_factory.mktemp("exported")
    assert main(["export-corpus", str(root), *map(str, SCENES), "--render", "vpt"]) == 0
    return root


def _validate(tmp_path: Path, name: str, *args: str) -> tuple[int, dict]:
    out = tmp_path / f"{name}.json"
    code = main(["validate", *args, "--json", str(out)])
    return code, json.loads(out.read_text())


def test_export_lists_every_request_with_its_files(exported):
    requests = json.loads((exported / "requests.json").read_text())
    assert [s["name"] for s in requests["scenes"]] == [p.stem for p in SCENES]
    for scene in requests["scenes"]:
        folder = exported / scene["folder"]
        names = {r["file"] for q in scene["requests"] for r in q["replicates"]}
        assert names <= {p.name for p in folder.glob("*.exr")}
        assert (exported / scene["scene"]).is_file()
        for q in scene["requests"]:
            for r in q["replicates"]:
                _, header = read_exr(folder / r["file"])
                assert (int(header["vpt_seed"]), int(header["vpt_spp"])) == (r["seed"], q["spp"])


def test_the_file_engine_gives_the_built_in_verdicts(exported, tmp_path, cache):
    code_vpt, vpt = _validate(tmp_path, "vpt", *map(str, SCENES))
    code_files, by_files = _validate(tmp_path, "files", *map(str, SCENES),
                                     "--engine", f"files:{exported / 'replicates'}")
    assert code_vpt == code_files == 0
    assert by_files["engine"].startswith("files:") and by_files["skipped"] == []
    for a, b in zip(vpt["scenes"], by_files["scenes"], strict=True):
        assert a["name"] == b["name"] and a["passed"] == b["passed"]
        assert a["verdict"]["p_value"] == b["verdict"]["p_value"]
        assert a["sequential"]["looks"] == b["sequential"]["looks"]
        assert a["verdict"]["rel_mdb_image"] == b["verdict"]["rel_mdb_image"]
        assert a["shader_invalid"] == b["shader_invalid"]


def test_the_file_engine_catches_a_biased_renderer(exported, tmp_path, cache):
    biased = tmp_path / "biased"
    folder = exported / "replicates" / "env_rough"
    for path in folder.glob("*.exr"):
        rgb, header = read_exr(path)
        scale = 1.03 if path.name.startswith("test_") else 1.0  # the pilot is left as it was
        write_exr(biased / "env_rough" / path.name, rgb * scale, header=header)
    code, out = _validate(tmp_path, "biased", str(SCENES[0]), "--engine", f"files:{biased}")
    assert code == 1 and not out["scenes"][0]["passed"]
    assert out["scenes"][0]["verdict"]["rel_bias"] == pytest.approx(0.03, abs=0.01)


def test_a_scene_an_engine_cannot_render_is_skipped_with_the_reason(exported, tmp_path, cache,
                                                                   capsys):
    only = tmp_path / "only_env_rough"
    (only / "env_rough").mkdir(parents=True)
    for path in (exported / "replicates" / "env_rough").glob("*.exr"):
        (only / "env_rough" / path.name).write_bytes(path.read_bytes())
    code, out = _validate(tmp_path, "partial", str(SCENES[0]), str(SCENES[1]),
                          "--engine", f"files:{only}")
    assert code == 0
    assert [s["name"] for s in out["scenes"]] == ["env_rough"]
    assert out["skipped"][0]["name"] == "far_shadow" and "no folder" in out["skipped"][0]["reason"]
    assert "SKIP far_shadow" in capsys.readouterr().out


def test_a_third_party_engine_is_judged_through_its_entry_point(tmp_path, cache, monkeypatch):
    toy = metadata.EntryPoint(name="toy", value="tests.helpers.toy_engine:make",
                              group=registry.GROUP)
    real = metadata.entry_points
    monkeypatch.setattr(registry.metadata, "entry_points",
                        lambda **kw: [*real(**kw), *([toy] if kw.get("group") == registry.GROUP
                                                     else [])])
    try:
        fair, _ = _validate(tmp_path, "fair", str(SCENES[0]), "--engine", "toy:0")
        biased, out = _validate(tmp_path, "toy", str(SCENES[0]), "--engine", "toy:0.03")
    finally:
        registry.forget(lambda key: key[0].startswith("toy"))
    assert (fair, biased) == (0, 1)
    assert out["scenes"][0]["vulkan"]["info"]["bias"] == 0.03


def test_shader_dir_needs_an_engine_with_shader_hooks(exported, capsys):
    code = main(["validate", str(SCENES[0]), "--engine", f"files:{exported / 'replicates'}",
                 "--shader-dir", str(exported)])
    assert code == 2
    assert "offers no shader-level hooks" in capsys.readouterr().err


def test_a_layout_file_round_trips_the_pass_accumulation_exactly(tmp_path):
    image = np.random.default_rng(3).random((2, 3, 3)).astype(np.float32) * 1e3
    files.write_replicate(tmp_path, SCENES[0], "x", image, 7, 9)
    back, _ = read_exr(tmp_path / "env_rough" / "x.exr")
    assert np.array_equal(back, image)
