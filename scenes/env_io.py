"""Environment maps: OpenEXR and Radiance .hdr (RGBE) reading, validation, and an .hdr writer.

Lat-long maps are returned as stored, row 0 at the top (+Y, see docs/conventions.md).
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np

from scenes.errors import InputError
from scenes.model import EnvMap
from vpt_common.exr import exr_size, read_channels

MAX_WIDTH = 16384
MAX_HEIGHT = 8192
MIN_SIDE = 2


def load_env(path: Path, scale: float = 1.0, rotation_y_deg: float = 0.0) -> EnvMap:
    """Read and validate an environment map into the scene model."""
    path = Path(path)
    if not (math.isfinite(scale) and scale >= 0.0):
        raise InputError(path, f"env scale {scale} must be finite and >= 0")
    if not math.isfinite(rotation_y_deg):
        raise InputError(path, f"env rotation {rotation_y_deg} must be finite")
    return EnvMap(
        pixels=read_env(path), source=path, scale=float(scale), rotation_y_deg=rotation_y_deg
    )


def read_env(path: Path) -> np.ndarray:
    """(H, W, 3) float32 linear radiance from .exr or .hdr; rejects NaN, Inf and negatives."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "environment map not found")
    suffix = path.suffix.lower()
    if suffix == ".exr":
        pixels = _read_exr(path)
    elif suffix in (".hdr", ".pic", ".rgbe"):
        pixels = read_hdr(path)
    else:
        raise InputError(path, f"unsupported environment map format {suffix!r} (.exr or .hdr)")
    _validate(path, pixels)
    return pixels


def _check_size(path: Path, width: int, height: int) -> None:
    if width > MAX_WIDTH or height > MAX_HEIGHT:
        raise InputError(path, f"{width}x{height} exceeds the limit of {MAX_WIDTH}x{MAX_HEIGHT}")
    if width < MIN_SIDE or height < MIN_SIDE:
        raise InputError(path, f"{width}x{height} is too small (at least {MIN_SIDE}x{MIN_SIDE})")


def _validate(path: Path, pixels: np.ndarray) -> None:
    bad = ~np.isfinite(pixels).all(axis=2)
    if bad.any():
        y, x = np.argwhere(bad)[0]
        raise InputError(
            path,
            f"{int(bad.sum())} texel(s) with NaN or Inf, the first at (x={x}, y={y}): "
            f"{pixels[y, x].tolist()}",
        )
    neg = (pixels < 0.0).any(axis=2)
    if neg.any():
        y, x = np.argwhere(neg)[0]
        raise InputError(
            path,
            f"{int(neg.sum())} texel(s) with negative values, the first at (x={x}, y={y}): "
            f"{pixels[y, x].tolist()}",
        )


# ---- OpenEXR -----------------------------------------------------------------------------------


def _read_exr(path: Path) -> np.ndarray:
    _check_size(path, *exr_size(path))  # from the header, before the pixels are allocated
    channels, _ = read_channels(path)
    if all(c in channels for c in "RGB"):
        rgb = np.stack([channels["R"], channels["G"], channels["B"]], axis=-1)
    elif "Y" in channels:  # luminance-only map
        rgb = np.repeat(channels["Y"][..., None], 3, axis=-1)
    else:
        raise InputError(path, f"no R, G, B (or Y) channels; found {sorted(channels)}")
    if rgb.dtype not in (np.float16, np.float32):
        raise InputError(path, f"channels are {rgb.dtype}, expected half or float")
    return np.ascontiguousarray(rgb, dtype=np.float32)


# ---- Radiance RGBE -----------------------------------------------------------------------------

_RESOLUTION = re.compile(rb"^([-+])([XY]) (\d+) ([-+])([XY]) (\d+)$")


def read_hdr(path: Path) -> np.ndarray:
    """Radiance RGBE (.hdr): flat, old-style RLE and new-style RLE scanlines.

    Decoding follows Greg Ward / Bruce Walter's rgbe.c (``m * 2^(e - 136)``, no half-texel
    offset), as stb_image and Mitsuba do. The EXPOSURE header is ignored (with a warning when it
    is not 1), as they also do.
    """
    path = Path(path)
    data = path.read_bytes()
    if not data.startswith(b"#?"):
        raise InputError(path, "not a Radiance HDR file (no '#?' signature)")
    pos = 0
    fmt = b"32-bit_rle_rgbe"
    while True:  # header lines, up to the blank line
        end = data.find(b"\n", pos)
        if end < 0:
            raise InputError(path, "truncated header (no blank line before the resolution)")
        line = data[pos:end].strip()
        pos = end + 1
        if not line:
            break
        if line.startswith(b"FORMAT="):
            fmt = line[7:]
        elif line.startswith(b"EXPOSURE="):
            try:
                exposure = float(line[9:])
            except ValueError:
                exposure = float("nan")
            if exposure != 1.0:
                warnings.warn(f"{path}: EXPOSURE={line[9:].decode()} ignored", stacklevel=3)
    if fmt != b"32-bit_rle_rgbe":
        raise InputError(path, f"unsupported pixel FORMAT {fmt.decode(errors='replace')}")
    end = data.find(b"\n", pos)
    match = _RESOLUTION.match(data[pos : end if end >= 0 else len(data)].strip())
    if match is None:
        raise InputError(path, "bad resolution line (expected e.g. '-Y 512 +X 1024')")
    pos = end + 1
    sign1, axis1, n1, sign2, axis2, n2 = match.groups()
    if axis1 == axis2:
        raise InputError(path, "bad resolution line (the same axis twice)")
    rows, cols = int(n1), int(n2)
    width, height = (cols, rows) if axis1 == b"Y" else (rows, cols)
    _check_size(path, width, height)

    rgbe = np.empty((rows, cols, 4), dtype=np.uint8)
    for r in range(rows):
        try:
            pos = _read_scanline(data, pos, rgbe[r])
        except IndexError as exc:
            raise InputError(path, f"truncated or corrupt pixel data at scanline {r}") from exc
        except ValueError as exc:
            raise InputError(path, f"corrupt RLE data at scanline {r}: {exc}") from exc

    # Reorient to row 0 = top (+Y), column 0 = left (-X).
    if axis1 == b"X":  # rows run along X: transpose to (Y, X)
        rgbe = rgbe.transpose(1, 0, 2)
        y_sign, x_sign = sign2, sign1
    else:
        y_sign, x_sign = sign1, sign2
    if y_sign == b"+":  # +Y first means bottom row first
        rgbe = rgbe[::-1]
    if x_sign == b"-":
        rgbe = rgbe[:, ::-1]
    return rgbe_to_float(np.ascontiguousarray(rgbe))


def _read_scanline(data: bytes, pos: int, out: np.ndarray) -> int:
    """Decode one scanline of ``len(out)`` pixels into ``out`` (W, 4); returns the new offset."""
    width = len(out)
    if (
        8 <= width <= 0x7FFF
        and data[pos] == 2
        and data[pos + 1] == 2
        and (data[pos + 2] << 8 | data[pos + 3]) == width
        and not data[pos + 2] & 0x80
    ):
        pos += 4
        for channel in range(4):  # new-style RLE: each channel run-length coded separately
            x = 0
            while x < width:
                count = data[pos]
                if count > 128:
                    count -= 128
                    if x + count > width:
                        raise ValueError("run past the end of the scanline")
                    out[x : x + count, channel] = data[pos + 1]
                    pos += 2
                else:
                    if count == 0 or x + count > width:
                        raise ValueError("bad literal count")
                    chunk = data[pos + 1 : pos + 1 + count]
                    if len(chunk) != count:
                        raise IndexError
                    out[x : x + count, channel] = np.frombuffer(chunk, dtype=np.uint8)
                    pos += 1 + count
                x += count
        return pos
    # Flat pixels; fast path unless an old-style run marker (1, 1, 1, n) appears.
    if pos + 4 * width > len(data):
        raise IndexError
    flat = np.frombuffer(data, dtype=np.uint8, count=4 * width, offset=pos).reshape(width, 4)
    if not ((flat[:, 0] == 1) & (flat[:, 1] == 1) & (flat[:, 2] == 1)).any():
        out[:] = flat
        return pos + 4 * width
    x, shift = 0, 0
    while x < width:
        pixel = data[pos : pos + 4]
        if len(pixel) != 4:
            raise IndexError
        pos += 4
        if pixel[0] == 1 and pixel[1] == 1 and pixel[2] == 1:
            if x == 0:
                raise ValueError("old-style run at the start of a scanline")
            count = pixel[3] << shift
            if x + count > width:
                raise ValueError("run past the end of the scanline")
            out[x : x + count] = out[x - 1]
            x += count
            shift += 8
        else:
            out[x] = np.frombuffer(pixel, dtype=np.uint8)
            x += 1
            shift = 0
    return pos


def rgbe_to_float(rgbe: np.ndarray) -> np.ndarray:
    e = rgbe[..., 3].astype(np.int32)
    scale = np.where(e > 0, np.ldexp(1.0, e - 136), 0.0)
    return (rgbe[..., :3].astype(np.float64) * scale[..., None]).astype(np.float32)


def float_to_rgbe(rgb: np.ndarray) -> np.ndarray:
    rgb = np.maximum(np.asarray(rgb, dtype=np.float64), 0.0)
    v = rgb.max(axis=-1)
    mantissa, exponent = np.frexp(v)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(v > 1e-32, mantissa * 256.0 / v, 0.0)
    out = np.zeros((*rgb.shape[:-1], 4), dtype=np.uint8)
    out[..., :3] = np.clip(rgb * scale[..., None], 0, 255).astype(np.uint8)
    out[..., 3] = np.where(v > 1e-32, np.clip(exponent + 128, 0, 255), 0).astype(np.uint8)
    return out


def write_hdr(path: Path, rgb: np.ndarray, rle: bool = True) -> None:
    """Write (H, W, 3) linear RGB as Radiance RGBE, '-Y H +X W', new-style RLE if ``rle``."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] < 3:
        raise ValueError(f"expected (H, W, 3) RGB, got shape {rgb.shape}")
    if not np.all(np.isfinite(rgb[..., :3])):
        raise ValueError("RGBE cannot store NaN or Inf")
    height, width = rgb.shape[:2]
    rgbe = float_to_rgbe(rgb[..., :3])
    out = bytearray(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
    out += f"-Y {height} +X {width}\n".encode()
    use_rle = rle and 8 <= width <= 0x7FFF
    for row in rgbe:
        if not use_rle:
            out += row.tobytes()
            continue
        out += bytes([2, 2, width >> 8, width & 0xFF])
        for channel in range(4):
            out += _rle_encode(row[:, channel].tobytes())
    Path(path).write_bytes(bytes(out))


def _rle_encode(values: bytes) -> bytes:
    """New-style RLE of one channel: runs of >= 4 equal bytes as runs, the rest as literals."""
    out = bytearray()
    i, n = 0, len(values)
    while i < n:
        run = 1
        while i + run < n and run < 127 and values[i + run] == values[i]:
            run += 1
        if run >= 4:
            out += bytes([128 + run, values[i]])
            i += run
            continue
        start = i  # a literal, up to the next run of 4 or 128 bytes
        while i < n and i - start < 128:
            if i + 3 < n and values[i] == values[i + 1] == values[i + 2] == values[i + 3]:
                break
            i += 1
        out += bytes([i - start]) + values[start:i]
    return bytes(out)
