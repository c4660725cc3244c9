"""`vpt bench --compare` at tiny sizes: the figures agree with each other (ratios are quotients,
rates are counts over seconds, the sides rendered the same paths). No timed assertion: speed
targets live in the benchmark's printed figures, not in tests."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from oracle.bench.traversal import stage_bare_shaders
from oracle.cli.main import main
from vulkan_pt.shader_compiler import STAGES

pytest.importorskip("mitsuba")

SIZE, SPP, REPLICATES, ROUNDS = 16, 2, 2, 2


@pytest.fixture(scope="module")
def figures(tmp_path_factory: pytest.TempPathFactory) -> dict:
    tmp = tmp_path_factory.mktemp("bench")
    mp = pytest.MonkeyPatch()
    mp.setenv("VPT_CACHE_DIR", str(tmp / "cache"))
    try:
        code = main(["bench", "--compare", "--scenes", "cornell", "alpha", "--size", str(SIZE),
                     "--spp", str(SPP), "--replicates", str(REPLICATES), "--rounds",
                     str(ROUNDS), "--reference-spp", "8", "--blas-counts", "1000", "4000",
                     "--alias-sizes", "64x32", "--before", "--json", str(tmp / "b.json")])
    finally:
        mp.undo()
    assert code == 0
    return json.loads((tmp / "b.json").read_text())


def close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-9)


def test_rates_are_counts_over_seconds(figures: dict) -> None:
    for scene in figures["scenes"]:
        for side in scene["sides"].values():
            assert len(side["rounds"]) == ROUNDS
            for r in [*side["rounds"], side]:
                assert close(r["paths_per_second"], r["paths"] / r["seconds"])
                if r["rays"] is not None:
                    assert close(r["rays_per_second"], r["rays"] / r["seconds"])
            assert side["paths"] == sum(r["paths"] for r in side["rounds"])


def test_every_side_renders_the_same_paths(figures: dict) -> None:
    paths = SIZE * SIZE * SPP * REPLICATES * ROUNDS
    for scene in figures["scenes"]:
        sides = scene["sides"]
        assert {s["paths"] for s in sides.values()} == {paths}
        assert sides["mitsuba"]["rays"] is None  # Mitsuba counts no rays
        max_rays = 2 * scene["settings"]["max_bounces"] + 1  # camera + bounce + shadow per vertex
        for name in ("vulkan", "baseline", "bare"):
            assert paths <= sides[name]["rays"] <= paths * max_rays
        # the baseline renders the same paths with the same numbers: the same rays
        assert sides["baseline"]["rays"] == sides["vulkan"]["rays"]


def test_ratios_are_quotients(figures: dict) -> None:
    for scene in figures["scenes"]:
        s, r = scene["sides"], scene["ratios"]
        assert close(r["paths_per_second_vulkan_over_mitsuba"],
                     s["vulkan"]["paths_per_second"] / s["mitsuba"]["paths_per_second"])
        assert close(r["rays_per_second_pt_over_bare"],
                     s["vulkan"]["rays_per_second"] / s["bare"]["rays_per_second"])
        per_round = [a["paths_per_second"] / b["paths_per_second"]
                     for a, b in zip(s["vulkan"]["rounds"], s["mitsuba"]["rounds"], strict=True)]
        assert all(close(a, b) for a, b in zip(
            r["per_round_paths_per_second_vulkan_over_mitsuba"], per_round, strict=True))


def test_equal_error_time_follows_from_the_variance(figures: dict) -> None:
    for scene in figures["scenes"]:
        for name in ("vulkan", "mitsuba"):
            e = scene["sides"][name]["equal_error"]
            assert e["replicates"] == REPLICATES * ROUNDS
            assert close(e["time_to_target_s"],
                         e["rel_variance"] * e["seconds"] / e["target_relmse"])
        assert "equal_error" not in scene["sides"]["bare"]
        assert close(scene["ratios"]["paths_per_second_vulkan_over_baseline"],
                     scene["sides"]["vulkan"]["paths_per_second"]
                     / scene["sides"]["baseline"]["paths_per_second"])


def test_memory_and_one_time_costs_are_reported(figures: dict) -> None:
    for scene in figures["scenes"]:
        for side in scene["sides"].values():
            mem = side["memory"]
            assert 0 < mem["rss_after_setup_bytes"] <= mem["peak_rss_bytes"]
        vk = scene["sides"]["vulkan"]["one_time"]
        assert all(vk[k] >= 0 for k in ("shader_compile_s", "blas_build_s", "blas_order_s",
                                        "pipeline_creation_s"))
        assert scene["sides"]["mitsuba"]["one_time"]["jit_first_render_s"] >= 0


def test_scaling_rows(figures: dict) -> None:
    blas = figures["blas_scaling"]
    assert [b["triangles"] for b in blas] == sorted(b["triangles"] for b in blas)
    assert [b["order"] for b in blas] == ["median", "morton"] * 2
    for b in blas:
        assert close(b["total_s"], b["order_s"] + b["build_s"])
    (alias,) = figures["alias_scaling"]
    assert (alias["width"], alias["height"]) == (64, 32)
    assert close(alias["total_s"], alias["weights_s"] + alias["build_s"])


def test_bare_shader_folder_replaces_only_shading(tmp_path: Path) -> None:
    d = stage_bare_shaders(tmp_path / "bare")
    assert (d / "include").is_symlink()
    from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR

    for stage, name in STAGES.items():
        same = (d / name).read_text() == (DEFAULT_SHADER_DIR / name).read_text()
        assert same == (stage not in ("closest_hit", "miss")), stage
