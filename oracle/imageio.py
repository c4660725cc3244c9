"""Image files: float32 OpenEXR with provenance attributes, PNG previews."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from vpt_common.atomic_write import atomic_output
from vpt_common.exr import read_exr, read_file_channels, write_exr

__all__ = ["read_exr", "write_exr"]  # where every layer writes EXR (vpt_common.exr)

NAN_COLOUR = (255, 0, 255)  # magenta: NaN / Inf pixels in previews


def read_exr_channels(path: Path) -> dict[str, np.ndarray]:
    """Every channel as float32 (H, W); layers ``name.R/G/B`` also grouped as (H, W, 3)."""
    channels, _ = read_file_channels(Path(path))
    out = {name: image.astype(np.float32) for name, image in channels.items()}
    layers = {name.rsplit(".", 1)[0] for name in channels if "." in name}
    for layer in sorted(layers):
        parts = [f"{layer}.{c}" for c in "RGB"]
        if all(p in channels for p in parts):
            out[layer] = np.stack([out[p] for p in parts], axis=-1)
    return out


def aces_fitted(rgb: np.ndarray) -> np.ndarray:
    """Stephen Hill's fit of the ACES RRT + sRGB ODT (linear Rec.709 in, display-linear out)."""
    input_matrix = np.array(
        [
            [0.59719, 0.35458, 0.04823],
            [0.07600, 0.90834, 0.01566],
            [0.02840, 0.13383, 0.83777],
        ]
    )
    output_matrix = np.array(
        [
            [1.60475, -0.53108, -0.07367],
            [-0.10208, 1.10813, -0.00605],
            [-0.00327, -0.07276, 1.07602],
        ]
    )
    v = rgb @ input_matrix.T
    v = (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.4329510) + 0.238081)
    return np.clip(v @ output_matrix.T, 0.0, 1.0)


def srgb_oetf(linear: np.ndarray) -> np.ndarray:
    linear = np.clip(linear, 0.0, 1.0)
    return np.where(
        linear <= 0.0031308, 12.92 * linear, 1.055 * np.power(linear, 1.0 / 2.4) - 0.055
    )


def tonemap_to_srgb8(rgb: np.ndarray, exposure: float = 1.0) -> np.ndarray:
    """Linear (H, W, >=3) -> (H, W, 3) uint8: exposure, ACES fitted, sRGB; NaN/Inf magenta."""
    rgb = np.asarray(rgb, dtype=np.float64)[..., :3]
    bad = ~np.isfinite(rgb).all(axis=-1)
    clean = np.where(bad[..., None], 0.0, np.maximum(rgb, 0.0)) * exposure
    out = np.round(srgb_oetf(aces_fitted(clean)) * 255.0).astype(np.uint8)
    out[bad] = NAN_COLOUR
    return out


def write_png_preview(path: Path, rgb: np.ndarray, exposure: float = 1.0) -> None:
    """Tonemapped 8-bit sRGB PNG, written atomically."""
    with atomic_output(Path(path)) as tmp:
        Image.fromarray(tonemap_to_srgb8(rgb, exposure)).save(tmp, format="PNG")
