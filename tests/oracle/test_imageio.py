"""EXR output with provenance attributes and PNG previews."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from oracle.imageio import (
    read_exr,
    read_exr_channels,
    tonemap_to_srgb8,
    write_exr,
    write_png_preview,
)
from scenes.errors import InputError


def test_exr_round_trip_with_header_and_extra_channels(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    rgb = rng.random((5, 7, 3), dtype=np.float32) * 100.0
    rgb[0, 0] = (1e-8, 3.0e5, 0.0)  # values that half floats would lose
    albedo = rng.random((5, 7, 3), dtype=np.float32)
    depth = rng.random((5, 7), dtype=np.float32)
    header = {"vpt.seed": "42", "vpt.spp": "256", "vpt.git": "abc1234-dirty", "settings": "{}"}
    path = tmp_path / "out" / "render.exr"  # the folder is created
    write_exr(path, rgb, header, extra_channels={"albedo": albedo, "depth": depth})

    out, attributes = read_exr(path)
    assert out.dtype == np.float32 and out.shape == (5, 7, 3)
    np.testing.assert_array_equal(out, rgb)
    assert attributes == header  # exactly the string attributes we wrote
    channels = read_exr_channels(path)
    np.testing.assert_array_equal(channels["albedo"], albedo)
    np.testing.assert_array_equal(channels["depth"], depth)
    assert {"albedo.R", "albedo.G", "albedo.B"} <= set(channels)
    assert list(tmp_path.joinpath("out").iterdir()) == [path]  # no temporary left behind


def test_exr_rgba_and_argument_checks(tmp_path: Path) -> None:
    rgba = np.ones((2, 3, 4), dtype=np.float32)
    rgba[..., 3] = 0.5
    write_exr(tmp_path / "a.exr", rgba, None)
    out, attributes = read_exr(tmp_path / "a.exr")
    assert out.shape == (2, 3, 4) and attributes == {}
    np.testing.assert_array_equal(out[..., 3], 0.5)

    with pytest.raises(ValueError, match="shape"):
        write_exr(tmp_path / "b.exr", np.ones((2, 3)), None)
    with pytest.raises(ValueError, match="reserved"):
        write_exr(tmp_path / "b.exr", rgba, {"compression": "none"})
    with pytest.raises(TypeError, match="str"):
        write_exr(tmp_path / "b.exr", rgba, {"spp": 4})  # type: ignore[dict-item]
    with pytest.raises(ValueError, match="extra channel"):
        write_exr(tmp_path / "b.exr", rgba, None, {"z": np.ones((3, 3))})
    with pytest.raises(InputError, match="not found"):
        read_exr(tmp_path / "missing.exr")


def test_tonemap_values() -> None:
    rgb = np.array(
        [[[0.0, 0.0, 0.0], [1e6, 1e6, 1e6], [np.nan, 0.5, 0.5], [0.18, 0.18, 0.18]]],
        dtype=np.float32,
    )
    out = tonemap_to_srgb8(rgb)
    assert out.dtype == np.uint8 and out.shape == (1, 4, 3)
    assert out[0, 0].tolist() == [0, 0, 0]
    assert out[0, 1].tolist() == [255, 255, 255]  # ACES fitted saturates to white
    assert out[0, 2].tolist() == [255, 0, 255]  # NaN: magenta
    grey = out[0, 3]
    assert grey[0] == grey[1] == grey[2] and 90 < grey[0] < 160  # mid grey stays mid
    brighter = tonemap_to_srgb8(rgb, exposure=4.0)
    assert brighter[0, 3, 0] > grey[0]


def test_png_preview(tmp_path: Path) -> None:
    rgb = np.zeros((3, 4, 3), dtype=np.float32)
    rgb[0, 0] = np.inf
    rgb[1, 1] = (0.5, 0.0, 0.0)
    path = tmp_path / "p.png"
    write_png_preview(path, rgb)
    with Image.open(path) as img:
        assert img.mode == "RGB" and img.size == (4, 3)
        pixels = np.asarray(img)
    assert pixels[0, 0].tolist() == [255, 0, 255]
    assert pixels[1, 1, 0] > 0 and pixels[2, 2].tolist() == [0, 0, 0]
