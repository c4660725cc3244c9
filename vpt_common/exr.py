"""OpenEXR reading: every channel as an array and the file's string attributes.

The binding raises bare RuntimeError / ValueError / OSError on a broken file; here every failure
becomes an InputError naming the file (exit code 2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vpt_common.errors import InputError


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
