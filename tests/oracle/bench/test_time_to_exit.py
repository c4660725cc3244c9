"""The time-to-exit benchmark's cold start: what a first run on a new shader directory has."""

from __future__ import annotations

from oracle.bench.time_to_exit import catalogue, cold_environment


def test_cold_environment_keeps_references_and_drops_compiled_shaders(tmp_path, monkeypatch):
    default = tmp_path / "user-cache"
    for kept in ("reference/ab/entry.npz", "blue_noise_v1_128x128_seed0.npy"):
        (default / kept).parent.mkdir(parents=True, exist_ok=True)
        (default / kept).write_bytes(b"x")
    for dropped in ("spirv/old.spv", "pipelines/cache.bin", "kernel-stage/k/a.spv"):
        (default / dropped).parent.mkdir(parents=True, exist_ok=True)
        (default / dropped).write_bytes(b"x")
    monkeypatch.setenv("VPT_CACHE_DIR", str(default))

    env = cold_environment(tmp_path / "cold")

    cold = tmp_path / "cold"
    assert env["VPT_CACHE_DIR"] == str(cold)
    assert env["MESA_SHADER_CACHE_DISABLE"] == "true"
    assert (cold / "reference" / "ab" / "entry.npz").read_bytes() == b"x"
    assert (cold / "blue_noise_v1_128x128_seed0.npy").is_symlink()
    assert sorted(p.name for p in cold.iterdir()) == ["blue_noise_v1_128x128_seed0.npy",
                                                       "reference"]


def test_catalogue_lists_each_defect_once_image_level_first():
    entries = catalogue()
    names = [m.name for _, m in entries]
    assert len(names) == len(set(names))
    levels = [lv for lv, _ in entries]
    assert levels == sorted(levels)  # "image" < "shader": the image half comes first
