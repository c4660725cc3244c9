"""`vpt export` / `vpt reference` through oracle.cli.mitsuba.register on a bare argparse parser."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from oracle.cli import mitsuba as cli
from tests.helpers import reference_scenes

# Never the user's reference cache (as every test of tests/reference/).
pytestmark = pytest.mark.usefixtures("isolated_reference_cache")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="vpt")
    sub = p.add_subparsers(dest="command", required=True)
    cli.register(sub)
    return p


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    return args.handler(args)


@pytest.mark.parametrize("command", ["export", "reference"])
def test_help(command, capsys):
    with pytest.raises(SystemExit) as info:
        parser().parse_args([command, "--help"])
    assert info.value.code == 0
    assert command in capsys.readouterr().out


def test_reference_writes_exr_and_json(tmp_path):
    gltf = tmp_path / "tiny.gltf"
    reference_scenes.write_tiny_gltf(gltf, emissive=(1.0, 0.5, 0.25))
    out, js = tmp_path / "ref.exr", tmp_path / "ref.json"
    argv = [
        "reference",
        str(gltf),
        "--width",
        "12",
        "--height",
        "8",
        "--spp",
        "4",
        "--replicates",
        "2",
        "--max-bounces",
        "1",
        "-o",
        str(out),
        "--json",
        str(js),
    ]
    assert run(argv) == 0
    info = json.loads(js.read_text())
    assert info["replicates"] == 2 and info["spp"] == 4 and not info["info"]["cache_hit"]
    assert info["nonfinite_pixels"] == [0, 0] and len(info["seconds"]) == 2
    assert info["renderer"] == "mitsuba"
    assert info["info"]["settings"]["max_bounces"] == 1 and info["info"]["variant"]

    from oracle.imageio import read_exr, read_exr_channels

    rgb, header = read_exr(out)
    assert rgb.shape == (8, 12, 3)
    np.testing.assert_allclose(rgb[4, 6], [1.0, 0.5, 0.25])  # the quad fills the centre
    assert header["vpt_replicates"] == "2" and header["vpt_kind"] == "mitsuba-reference"
    assert read_exr_channels(out)["variance_of_mean"].shape == (8, 12, 3)

    assert run(argv) == 0  # again: from the cache
    assert json.loads(js.read_text())["info"]["cache_hit"]
    assert run([*argv, "--no-cache"]) == 0
    assert not json.loads(js.read_text())["info"]["cache_hit"]


def test_export_writes_xml(tmp_path):
    gltf = tmp_path / "tiny.gltf"
    reference_scenes.write_tiny_gltf(gltf)
    assert (
        run(["export", str(gltf), "--width", "10", "--height", "6", "-o", str(tmp_path / "x")]) == 0
    )
    text = (tmp_path / "x" / "scene.xml").read_text()
    assert '<integer name="width" value="10" />' in text and "meshes/0000.ply" in text


def test_missing_scene_is_an_input_error(tmp_path):
    from scenes.errors import InputError

    with pytest.raises(InputError):
        run(["reference", str(tmp_path / "nope.gltf"), "--replicates", "2"])
