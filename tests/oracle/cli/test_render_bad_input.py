"""Bad input that needs the Vulkan side (shader folders, shader compilation, devices): a clear
message naming the file and the problem, exit code 2 (3 for the device), no traceback. Scene
files, env maps, options and output paths are the table of
tests/oracle/cli/test_hostile_input.py."""

from __future__ import annotations

import shutil

import pytest

from oracle.cli.main import main
from tests.helpers.paths import SCENES


def run_cli(capsys, *argv: str) -> tuple[int, str]:
    code = main(["render", *argv, "--spp", "1", "--width", "8", "--height", "8", "--no-progress"])
    err = capsys.readouterr().err
    return code, err


def assert_clean_error(code: int, err: str, names: str, problem: str) -> None:
    assert code == 2
    assert names in err, err
    assert problem.lower() in err.lower(), err
    assert "Traceback" not in err


def test_missing_shader_dir(tmp_path, capsys):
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
