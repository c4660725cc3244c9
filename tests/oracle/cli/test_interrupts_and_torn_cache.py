"""Ctrl-C mid-render and mid-write: exit code 130, one line on stderr, and no file under a final
name that is not complete (outputs are written to a temporary name, then renamed). A torn or
foreign reference cache entry is rendered again through `vpt reference`, never trusted."""

from __future__ import annotations

import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest

import tests.helpers.hostile_inputs as h
from oracle.cli.main import main


def render_argv(scene: Path, out: Path, spp: int = 4) -> list[str]:
    return ["render", str(scene), "--spp", str(spp), "--width", "8", "--height", "8",
            "--no-progress", "-o", str(out / "image.exr"), "--stats-json", str(out / "stats.json")]


def reference_argv(scene: Path, out: Path) -> list[str]:
    return ["reference", str(scene), "--width", "8", "--height", "8", "--spp", "1",
            "--replicates", "2", "-o", str(out / "ref.exr"), "--json", str(out / "ref.json")]


def assert_interrupted(code: int, err: str) -> None:
    assert code == 130
    assert len(err.splitlines()) == 1 and "interrupted" in err and "Traceback" not in err, err


def test_ctrl_c_in_the_frame_loop_writes_nothing(tmp_path, capsys, monkeypatch):
    from vulkan_pt.renderer import Renderer

    real_render = Renderer.render

    def one_frame_then_ctrl_c(self, spp, **kwargs):
        real_render(self, 1)
        raise KeyboardInterrupt

    monkeypatch.setattr(Renderer, "render", one_frame_then_ctrl_c)
    scene, out = h.valid_scene(tmp_path / "in"), tmp_path / "out"
    code = main(render_argv(scene, out, spp=64))
    assert_interrupted(code, capsys.readouterr().err)
    assert not out.exists()


class TornExrWriter:
    """Stands in for OpenEXR.File: writes the first bytes of an EXR, then Ctrl-C."""

    def __init__(self, header: dict, channels: dict) -> None:
        self.channels = channels

    def __enter__(self) -> TornExrWriter:
        return self

    def __exit__(self, *exc: object) -> bool:
        return False

    def write(self, path: str) -> None:
        Path(path).write_bytes(b"v/1\x01" + b"\0" * 64)  # OpenEXR's magic, then nothing
        raise KeyboardInterrupt


def test_ctrl_c_while_the_exr_is_written_keeps_the_previous_file(tmp_path, capsys, monkeypatch):
    import OpenEXR

    scene, out = h.valid_scene(tmp_path / "in"), tmp_path / "out"
    out.mkdir()
    (out / "image.exr").write_bytes(b"the previous complete render")
    torn = types.SimpleNamespace(File=TornExrWriter, ZIP_COMPRESSION=OpenEXR.ZIP_COMPRESSION,
                                 scanlineimage=OpenEXR.scanlineimage)
    monkeypatch.setitem(sys.modules, "OpenEXR", torn)
    code = main(render_argv(scene, out))
    assert_interrupted(code, capsys.readouterr().err)
    assert (out / "image.exr").read_bytes() == b"the previous complete render"
    assert sorted(p.name for p in out.iterdir()) == ["image.exr"]  # no temporary left behind


def test_ctrl_c_between_replicates_writes_no_output_and_no_cache_entry(
    tmp_path, capsys, monkeypatch
):
    import reference.ground_truth as ground_truth

    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "cache"))
    real_replicate = ground_truth._render_replicate
    calls: list[int] = []

    def ctrl_c_at_the_second(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real_replicate(*args, **kwargs)

    monkeypatch.setattr(ground_truth, "_render_replicate", ctrl_c_at_the_second)
    scene, out = h.valid_scene(tmp_path / "in"), tmp_path / "out"
    code = main(reference_argv(scene, out))
    assert_interrupted(code, capsys.readouterr().err)
    assert len(calls) == 2
    assert not out.exists()
    assert not list((tmp_path / "cache").rglob("*.*"))


# ---- the reference cache ------------------------------------------------------------------


def truncate_npz(entry: Path) -> None:
    entry.write_bytes(entry.read_bytes()[:100])


def garbage_json(entry: Path) -> None:
    entry.with_suffix(".json").write_text("{ torn")


def wrong_fields_json(entry: Path) -> None:
    entry.with_suffix(".json").write_text(json.dumps({"renderer": "mitsuba", "spp": "many"}))


def foreign_shape(entry: Path) -> None:
    """A whole entry whose images are not of the request's size (a foreign writer's)."""
    small = np.zeros((2, 2, 3))
    np.savez_compressed(entry, mean=small, variance_of_mean=small, images=small[None])


@pytest.mark.parametrize("tear", [truncate_npz, garbage_json, wrong_fields_json, foreign_shape])
def test_a_torn_cache_entry_is_rendered_again(tear, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "cache"))
    scene, out = h.valid_scene(tmp_path / "in"), tmp_path / "out"
    argv = reference_argv(scene, out)

    def cache_hit() -> bool:
        assert main(argv) == 0, capsys.readouterr().err
        return json.loads((out / "ref.json").read_text())["info"]["cache_hit"]

    assert not cache_hit()
    (entry,) = (tmp_path / "cache" / "reference").glob("*.npz")
    tear(entry)
    assert not cache_hit()  # rendered again, and the entry rewritten whole
    assert cache_hit()
    from oracle.imageio import read_exr

    assert read_exr(out / "ref.exr")[0].shape == (8, 8, 3)


def test_an_unwritable_cache_is_a_warning_not_a_failure(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "cache-is-a-file"
    blocker.write_text("")
    monkeypatch.setenv("VPT_CACHE_DIR", str(blocker))
    scene, out = h.valid_scene(tmp_path / "in"), tmp_path / "out"
    assert main(reference_argv(scene, out)) == 0
    err = capsys.readouterr().err
    assert any("warning:" in line and "reference not cached" in line for line in err.splitlines())
    assert (out / "ref.exr").is_file() and blocker.read_text() == ""
