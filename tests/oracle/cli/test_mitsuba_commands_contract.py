"""`vpt reference` / `vpt export` through `vpt`'s entry point: the cache on a real corpus scene
(a repeated request is a hit, changing one texture invalidates it), unsupported material
extensions (a warning naming them, an error with --strict), and exit code 2 on bad input."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from oracle.cli.main import main
from tests.helpers.paths import SCENES

# Never the user's reference cache (as every test of tests/reference/).
pytestmark = pytest.mark.usefixtures("isolated_reference_cache")

SMALL = ["--width", "16", "--height", "16", "--spp", "4", "--replicates", "2"]


def copy_scene(tmp_path: Path, name: str) -> Path:
    dst = tmp_path / "scene"
    dst.mkdir()
    for f in SCENES.glob(f"{name}*"):
        shutil.copy(f, dst / f.name)
    return dst / f"{name}.json"


def reference(tmp_path: Path, manifest: Path, tag: str) -> dict:
    out = tmp_path / f"{tag}.json"
    code = main(["reference", str(manifest), *SMALL, "-o", str(tmp_path / f"{tag}.exr"),
                 "--json", str(out)])
    assert code == 0
    return json.loads(out.read_text())["info"]


def test_cache_hit_then_a_changed_texture_invalidates(tmp_path, monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "cache"))
    manifest = copy_scene(tmp_path, "alpha")
    first = reference(tmp_path, manifest, "a")
    second = reference(tmp_path, manifest, "b")
    assert not first["cache_hit"] and second["cache_hit"]
    texture = manifest.parent / "alpha_mask.png"
    pixels = np.array(Image.open(texture))
    pixels[0, 0, 0] ^= 1  # one texel, one bit
    Image.fromarray(pixels).save(texture)
    third = reference(tmp_path, manifest, "c")
    assert not third["cache_hit"]


def with_material_extension(tmp_path: Path) -> Path:
    manifest = copy_scene(tmp_path, "cornell")
    gltf = manifest.parent / "cornell.gltf"
    doc = json.loads(gltf.read_text())
    doc.setdefault("extensionsUsed", []).append("KHR_materials_clearcoat")
    doc["materials"][0].setdefault("extensions", {})["KHR_materials_clearcoat"] = {
        "clearcoatFactor": 1.0}
    gltf.write_text(json.dumps(doc))
    return manifest


def test_unsupported_material_extension_warns_naming_it(tmp_path, capsys):
    manifest = with_material_extension(tmp_path)
    assert main(["export", str(manifest), "-o", str(tmp_path / "xml")]) == 0
    warned = [line for line in capsys.readouterr().err.splitlines() if "warning:" in line]
    assert any("KHR_materials_clearcoat" in line for line in warned)  # one line each


def test_unsupported_material_extension_is_an_error_with_strict(tmp_path, capsys):
    manifest = with_material_extension(tmp_path)
    code = main(["export", str(manifest), "--strict", "-o", str(tmp_path / "xml")])
    err = capsys.readouterr().err
    assert code == 2 and "KHR_materials_clearcoat" in err and "cornell.gltf" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("command", ["export", "reference"])
def test_bad_input_exits_2_naming_the_file(tmp_path, capsys, command):
    broken = tmp_path / "broken.gltf"
    broken.write_text("{ not json")
    args = [command, str(broken), "-o", str(tmp_path / ("x" if command == "export" else "x.exr"))]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "broken.gltf" in err and "Traceback" not in err
