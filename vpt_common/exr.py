"""OpenEXR files: float32 RGB with string attributes written atomically, every channel read back as
an array with the file's string attributes.

The binding raises bare RuntimeError / ValueError / OSError on a broken file; here every failure
becomes an InputError naming the file (exit code 2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vpt_common.atomic_write import atomic_output
from vpt_common.errors import InputError

# Attributes OpenEXR writes itself; callers' string attributes must not shadow them.
_RESERVED = frozenset(
    {
        "channels",
        "compression",
        "dataWindow",
        "displayWindow",
        "lineOrder",
        "pixelAspectRatio",
        "screenWindowCenter",
        "screenWindowWidth",
        "type",
        "tiles",
        "name",
        "version",
        "chunkCount",
    }
)


def exr_size(path: Path) -> tuple[int, int]:
    """(width, height) of the data window, read from the header alone (no pixels), so that a
    caller can refuse a huge file before allocating it."""
    import OpenEXR

    try:
        with OpenEXR.File(str(path), header_only=True) as f:
            (x0, y0), (x1, y1) = (np.array(v) for v in f.header()["dataWindow"])
    except Exception as exc:
        raise InputError(path, f"cannot read OpenEXR file ({exc})") from exc
    return int(x1 - x0 + 1), int(y1 - y0 + 1)


def read_channels(path: Path) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Every channel, by name, as stored (half or float), and the string attributes."""
    import OpenEXR

    try:
        # Copy inside the block: the binding releases its buffers (and clears header()) when
        # the file closes.
        with OpenEXR.File(str(path), separate_channels=True) as f:
            attributes = {k: v for k, v in f.header().items() if isinstance(v, str)}
            channels = {name: np.array(ch.pixels) for name, ch in f.channels().items()}
    except Exception as exc:
        raise InputError(path, f"cannot read OpenEXR file ({exc})") from exc
    return channels, attributes


def write_exr(
    path: Path,
    rgb: np.ndarray,
    header: dict[str, str] | None = None,
    extra_channels: dict[str, np.ndarray] | None = None,
) -> None:
    """Write (H, W, 3|4) as float32 R, G, B[, A], ZIP-compressed, with string attributes.

    ``extra_channels``: name -> (H, W) becomes channel ``name``; (H, W, 3) becomes
    ``name.R``, ``name.G``, ``name.B`` (an EXR layer). The file is written atomically.
    """
    import OpenEXR

    path = Path(path)
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] not in (3, 4):
        raise ValueError(f"expected (H, W, 3) or (H, W, 4), got shape {rgb.shape}")
    height, width = rgb.shape[:2]
    channels: dict[str, np.ndarray] = {
        name: np.ascontiguousarray(rgb[..., i], dtype=np.float32)
        for i, name in enumerate("RGBA"[: rgb.shape[2]])
    }
    for name, image in (extra_channels or {}).items():
        image = np.asarray(image)
        if image.shape[:2] != (height, width):
            raise ValueError(f"extra channel {name!r}: shape {image.shape} != {(height, width)}")
        if image.ndim == 2 or (image.ndim == 3 and image.shape[2] == 1):
            channels[name] = np.ascontiguousarray(image.reshape(height, width), dtype=np.float32)
        elif image.ndim == 3 and image.shape[2] in (3, 4):
            for i, c in enumerate("RGBA"[: image.shape[2]]):
                channels[f"{name}.{c}"] = np.ascontiguousarray(image[..., i], dtype=np.float32)
        else:
            raise ValueError(f"extra channel {name!r}: unsupported shape {image.shape}")

    attributes: dict[str, object] = {
        "compression": OpenEXR.ZIP_COMPRESSION,
        "type": OpenEXR.scanlineimage,
    }
    for key, value in (header or {}).items():
        if key in _RESERVED:
            raise ValueError(f"header attribute {key!r} is reserved by OpenEXR")
        if not isinstance(value, str):
            raise TypeError(f"header attribute {key!r} must be a str, got {type(value).__name__}")
        attributes[key] = value

    with atomic_output(path) as tmp, OpenEXR.File(attributes, channels) as f:
        f.write(str(tmp))


def read_exr(path: Path) -> tuple[np.ndarray, dict[str, str]]:
    """(H, W, 3|4) float32 RGB[A] and the file's string attributes."""
    channels, attributes = read_file_channels(Path(path))
    names = ["R", "G", "B"] + (["A"] if "A" in channels else [])
    if not all(c in channels for c in names):
        raise InputError(path, f"no R, G, B channels; found {sorted(channels)}")
    rgb = np.stack([channels[c] for c in names], axis=-1).astype(np.float32)
    return rgb, attributes


def read_file_channels(path: Path) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """read_channels, with a missing file named as such."""
    if not path.is_file():
        raise InputError(path, "EXR file not found")
    return read_channels(path)
