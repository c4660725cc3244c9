"""Bad input: a clear message naming the file and the problem, exit code 2, no traceback."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from oracle.cli.main import main
from tests.vulkan_pt.conftest import SCENES

TRIANGLE = {
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 2]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.01}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "buffers": [
        {
            "byteLength": 36,
            "uri": "data:application/octet-stream;base64,"
            "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA",
        }
    ],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [
        {
            "bufferView": 0,
            "componentType": 5126,
            "count": 3,
            "type": "VEC3",
            "min": [0, 0, 0],
            "max": [1, 1, 0],
        }
    ],
}


def run_cli(capsys, *argv: str) -> tuple[int, str]:
    code = main(["render", *argv, "--spp", "1", "--width", "8", "--height", "8", "--no-progress"])
    err = capsys.readouterr().err
    return code, err


def write_gltf(path: Path, doc: dict) -> Path:
    path.write_text(json.dumps(doc))
    return path


def assert_clean_error(code: int, err: str, names: str, problem: str) -> None:
    assert code == 2
    assert names in err, err
    assert problem.lower() in err.lower(), err
    assert "Traceback" not in err


def test_malformed_gltf(tmp_path, capsys):
    bad = tmp_path / "broken.gltf"
    bad.write_text('{"asset": {"version": "2.0"}, "nodes": [')
    code, err = run_cli(capsys, str(bad), "-o", str(tmp_path / "o.exr"))
    assert_clean_error(code, err, "broken.gltf", "json")


def test_missing_texture_file(tmp_path, capsys):
    doc = dict(TRIANGLE)
    doc["images"] = [{"uri": "nowhere.png"}]
    doc["textures"] = [{"source": 0}]
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    doc["meshes"] = [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}]
    path = write_gltf(tmp_path / "tex.gltf", doc)
    code, err = run_cli(capsys, str(path), "-o", str(tmp_path / "o.exr"))
    assert_clean_error(code, err, "nowhere.png", "not found")


def test_unsupported_required_extension(tmp_path, capsys):
    doc = dict(TRIANGLE)
    doc["extensionsUsed"] = doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    path = write_gltf(tmp_path / "draco.gltf", doc)
    code, err = run_cli(capsys, str(path), "-o", str(tmp_path / "o.exr"))
    assert_clean_error(code, err, "draco.gltf", "KHR_draco_mesh_compression")


def test_nan_texel_in_env_map(tmp_path, capsys):
    from oracle.imageio import write_exr

    env = np.ones((8, 16, 3), dtype=np.float32)
    env[3, 5, 1] = np.nan
    env_path = tmp_path / "nan_env.exr"
    write_exr(env_path, env, None)
    path = write_gltf(tmp_path / "tri.gltf", TRIANGLE)
    code, err = run_cli(capsys, str(path), "--env", str(env_path), "-o", str(tmp_path / "o.exr"))
    assert_clean_error(code, err, "nan_env.exr", "nan")


@pytest.mark.parametrize("flag,value", [("--width", "0"), ("--spp", "-3"), ("--height", "100000")])
def test_absurd_sizes(tmp_path, capsys, flag, value):
    path = write_gltf(tmp_path / "tri.gltf", TRIANGLE)
    code = main(["render", str(path), flag, value, "--no-progress", "-o", str(tmp_path / "o.exr")])
    err = capsys.readouterr().err
    assert_clean_error(code, err, "tri.gltf", flag)


def test_missing_scene_and_shader_dir(tmp_path, capsys):
    code, err = run_cli(capsys, str(tmp_path / "absent.gltf"))
    assert_clean_error(code, err, "absent.gltf", "not found")
    shaders = tmp_path / "shaders"
    shaders.mkdir()
    code, err = run_cli(capsys, str(SCENES / "cornell.json"), "--shader-dir", str(shaders))
    assert_clean_error(code, err, "reference_view.rgen", "missing")


def test_shader_compile_error_names_the_file(tmp_path, capsys):
    from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR

    shaders = tmp_path / "shaders"
    shutil.copytree(DEFAULT_SHADER_DIR, shaders)
    (shaders / "miss.rmiss").write_text("#version 460\nvoid main() { syntax error }\n")
    code, err = run_cli(
        capsys,
        str(SCENES / "cornell.json"),
        "--shader-dir",
        str(shaders),
        "-o",
        str(tmp_path / "o.exr"),
    )
    assert_clean_error(code, err, "miss.rmiss", "compilation failed")


def test_unusable_device_is_a_clean_error_with_exit_code_3(tmp_path, capsys, monkeypatch):
    """No ray-tracing device (here: a Context that fails as it would without a GPU)."""
    from vulkan_pt import _core

    def no_gpu(device, validation):
        raise RuntimeError("no GPU with VK_KHR_ray_tracing_pipeline found")

    monkeypatch.setattr(_core, "Context", no_gpu)
    code, err = run_cli(capsys, str(SCENES / "cornell.json"), "--device", "gpu",
                        "-o", str(tmp_path / "o.exr"))
    assert code == 3
    assert "cannot open Vulkan device 'gpu'" in err and "Traceback" not in err


def test_unknown_device_name_raises_device_error(cornell):
    from scenes.settings import RenderSettings
    from vulkan_pt.errors import DeviceError
    from vulkan_pt.renderer import PassOptions, Renderer

    scene, _ = cornell
    with pytest.raises(DeviceError, match="nonsense"):
        Renderer(scene, RenderSettings(width=8, height=8, spp=1), PassOptions(device="nonsense"))
