"""Environment map I/O: EXR and Radiance HDR round trips, and rejection of bad texels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import OpenEXR
import pytest

from scenes.env_io import float_to_rgbe, load_env, read_env, rgbe_to_float, write_hdr
from scenes.errors import InputError


def _write_exr(path: Path, pixels: np.ndarray) -> None:
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    channels = {"RGBA" if pixels.shape[2] == 4 else "RGB": pixels}
    with OpenEXR.File(header, channels) as f:
        f.write(str(path))


def _sky(height: int = 16, width: int = 32) -> np.ndarray:
    rng = np.random.default_rng(7)
    pixels = rng.gamma(0.5, 2.0, size=(height, width, 3)).astype(np.float32)
    pixels[0] = 0.0  # an exact-zero row
    pixels[3, 5] = (5000.0, 1e-3, 0.0)  # a bright sun texel with a tiny channel
    return pixels


@pytest.mark.parametrize("dtype", [np.float32, np.float16])
@pytest.mark.parametrize("alpha", [False, True])
def test_exr_round_trip(tmp_path: Path, dtype: type, alpha: bool) -> None:
    pixels = _sky().astype(dtype)
    stored = np.concatenate([pixels, np.ones_like(pixels[..., :1])], axis=2) if alpha else pixels
    path = tmp_path / "sky.exr"
    _write_exr(path, stored)
    out = read_env(path)
    assert out.shape == (16, 32, 3) and out.dtype == np.float32
    np.testing.assert_array_equal(out, pixels.astype(np.float32))


@pytest.mark.parametrize("rle", [True, False])
def test_hdr_round_trip(tmp_path: Path, rle: bool) -> None:
    pixels = _sky(8, 40)
    pixels[5, 10:30] = 0.75  # a long constant run exercises the RLE run path
    path = tmp_path / "sky.hdr"
    write_hdr(path, pixels, rle=rle)
    out = read_env(path)
    assert out.shape == pixels.shape and out.dtype == np.float32
    # RGBE keeps 8 mantissa bits relative to the largest channel of each texel.
    tolerance = pixels.max(axis=2, keepdims=True) / 128.0
    assert np.all(np.abs(out - pixels) <= tolerance)
    np.testing.assert_array_equal(out[0], 0.0)
    np.testing.assert_array_equal(out[5, 10:30], 0.75)  # 0.75 is exact in RGBE
    size = path.stat().st_size
    assert (size < 8 * 40 * 4) if rle else (size > 8 * 40 * 4)


def test_rgbe_exact_values() -> None:
    rgb = np.array([[1.0, 0.5, 0.25], [0.0, 0.0, 0.0], [3.0, 0.0, 1.5]], dtype=np.float32)
    rgbe = float_to_rgbe(rgb)
    assert rgbe[0].tolist() == [128, 64, 32, 129]
    assert rgbe[1].tolist() == [0, 0, 0, 0]
    np.testing.assert_array_equal(rgbe_to_float(rgbe), rgb)


def test_hdr_old_style_rle_and_bottom_up_orientation(tmp_path: Path) -> None:
    # 2 rows of 4 pixels, '+Y' (bottom row first); the stored first row uses an old-style run.
    a, c = [128, 0, 0, 129], [0, 128, 0, 129]  # red 1.0, green 1.0
    bottom = bytes([*a, 1, 1, 1, 3])  # a, then 3 repeats of it
    top = bytes(c * 4)
    path = tmp_path / "old.hdr"
    path.write_bytes(b"#?RGBE\nFORMAT=32-bit_rle_rgbe\n\n+Y 2 +X 4\n" + bottom + top)
    out = read_env(path)
    np.testing.assert_array_equal(out[0], np.tile([0.0, 1.0, 0.0], (4, 1)))  # top row first
    np.testing.assert_array_equal(out[1], np.tile([1.0, 0.0, 0.0], (4, 1)))


def test_nan_texel_rejected_naming_file_and_texel(tmp_path: Path) -> None:
    pixels = _sky()
    pixels[4, 7, 1] = np.nan
    pixels[9, 2, 0] = np.inf
    path = tmp_path / "nan.exr"
    _write_exr(path, pixels)
    with pytest.raises(InputError) as exc:
        read_env(path)
    assert exc.value.path == path
    assert "2 texel(s)" in exc.value.problem and "NaN or Inf" in exc.value.problem
    assert "(x=7, y=4)" in exc.value.problem
    assert str(path) in str(exc.value)


def test_negative_texel_rejected(tmp_path: Path) -> None:
    pixels = _sky()
    pixels[1, 3, 2] = -0.5
    path = tmp_path / "neg.exr"
    _write_exr(path, pixels)
    with pytest.raises(InputError) as exc:
        read_env(path)
    assert exc.value.path == path and "negative" in exc.value.problem
    assert "(x=3, y=1)" in exc.value.problem


def test_size_limits_and_bad_files(tmp_path: Path) -> None:
    tiny = tmp_path / "tiny.exr"
    _write_exr(tiny, np.ones((1, 4, 3), np.float32))
    with pytest.raises(InputError, match="too small"):
        read_env(tiny)

    huge = tmp_path / "huge.hdr"  # only the header: the size check comes before the pixels
    huge.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8193 +X 16384\n")
    with pytest.raises(InputError, match="exceeds") as exc:
        read_env(huge)
    assert exc.value.path == huge

    truncated = tmp_path / "cut.hdr"
    write_hdr(truncated, _sky(8, 16))
    truncated.write_bytes(truncated.read_bytes()[:-40])
    with pytest.raises(InputError, match="scanline"):
        read_env(truncated)

    garbage = tmp_path / "garbage.exr"
    garbage.write_bytes(b"not an exr")
    with pytest.raises(InputError, match="cannot read OpenEXR") as exc:
        read_env(garbage)
    assert exc.value.path == garbage

    with pytest.raises(InputError, match="unsupported environment map format"):
        (tmp_path / "sky.png").write_bytes(b"")
        read_env(tmp_path / "sky.png")
    with pytest.raises(InputError, match="not found"):
        read_env(tmp_path / "absent.exr")


def test_load_env_fields(tmp_path: Path) -> None:
    path = tmp_path / "sky.exr"
    _write_exr(path, _sky(4, 8))
    env = load_env(path, scale=0.5, rotation_y_deg=30.0)
    assert env.source == path and env.scale == 0.5 and env.rotation_y_deg == 30.0
    assert env.pixels.shape == (4, 8, 3)
    with pytest.raises(InputError, match="scale"):
        load_env(path, scale=-1.0)
