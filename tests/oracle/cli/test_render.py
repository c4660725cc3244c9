"""`vpt render` end to end: EXR with its header, PNG preview, stats JSON with the pipeline."""

from __future__ import annotations

import json

import numpy as np

from oracle.cli.main import main
from oracle.imageio import read_exr, read_exr_channels
from tests.helpers.paths import SCENES


def test_render_writes_exr_png_and_stats(tmp_path, capsys):
    out = tmp_path / "alpha.exr"
    stats = tmp_path / "stats.json"
    code = main(["render", str(SCENES / "alpha.json"), "--spp", "3", "--width", "20",
                 "--height", "12", "--seed", "5", "--max-clamp", "0", "--no-progress",
                 "-o", str(out), "--stats-json", str(stats)])
    assert code == 0, capsys.readouterr().err
    rgb, header = read_exr(out)
    assert rgb.shape == (12, 20, 3) and np.isfinite(rgb).all()
    assert header["vpt_spp"] == "3" and header["vpt_seed"] == "5"
    settings = json.loads(header["vpt_settings"])
    assert settings["width"] == 20 and settings["max_bounces"] == 3
    assert header["vpt_git_revision"]
    channels = read_exr_channels(out)
    assert any(name.startswith("albedo") for name in channels)
    assert out.with_suffix(".png").stat().st_size > 0
    report = json.loads(stats.read_text())
    assert report["spp"] == 3
    assert report["pipeline"]["recursion_depth"] == 2
    assert "anyhit" in report["pipeline"]["stages"]  # the alpha scene needs the any-hit
    assert report["pipeline"]["features"]["HAS_ALPHA"] is True
    assert set(report["pipeline"]["sbt_regions"]) == {"raygen", "miss", "hit", "callable"}
    assert report["stats"]["paths"] == 3 * 20 * 12
    assert report["stats"]["nan_samples"] == 0


def test_same_seed_is_reproducible_and_seeds_differ(tmp_path):
    paths = []
    for name, seed in (("a", "1"), ("b", "1"), ("c", "2")):
        p = tmp_path / f"{name}.exr"
        assert main(["render", str(SCENES / "cornell.json"), "--spp", "2", "--width", "16",
                     "--height", "16", "--seed", seed, "--no-progress", "-o", str(p)]) == 0
        paths.append(read_exr(p)[0])
    np.testing.assert_array_equal(paths[0], paths[1])
    assert np.abs(paths[0] - paths[2]).max() > 0
