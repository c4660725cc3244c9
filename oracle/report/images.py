"""Images for the pages: tonemapped PNG previews and false-colour maps as data: URIs, with
colour bars. The maps are computed from the EXRs (linear radiance) the commands wrote."""

from __future__ import annotations

import base64
import io
import zlib

import numpy as np
from PIL import Image

from oracle.imageio import tonemap_to_srgb8
from oracle.report.html import esc

LUMINANCE = np.array([0.212671, 0.715160, 0.072169])
REL_ERROR_EPS = 1e-2  # the relative error's denominator guard (as relMSE's)
# Magma (matplotlib's) at nine stops; diverging blue-white-red for signed maps.
MAGMA = np.array([(0, 0, 4), (28, 16, 68), (79, 18, 123), (129, 37, 129), (181, 54, 122),
                  (229, 80, 100), (251, 135, 97), (254, 194, 135), (252, 253, 191)], float)
DIVERGING = np.array([(33, 102, 172), (103, 169, 207), (209, 229, 240), (247, 247, 247),
                      (253, 219, 199), (239, 138, 98), (178, 24, 43)], float)


def png_uri(rgb8: np.ndarray) -> str:
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgb8, dtype=np.uint8)).save(buf, format="PNG",
                                                                       optimize=True)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def colormap(t: np.ndarray, table: np.ndarray = MAGMA) -> np.ndarray:
    """t in [0, 1] (clipped; NaN grey) -> uint8 RGB by linear interpolation of ``table``."""
    t = np.asarray(t, dtype=np.float64)
    bad = ~np.isfinite(t)
    u = np.clip(np.where(bad, 0.0, t), 0.0, 1.0) * (len(table) - 1)
    i = np.minimum(u.astype(int), len(table) - 2)
    f = (u - i)[..., None]
    out = table[i] * (1 - f) + table[i + 1] * f
    out[bad] = (128, 128, 128)
    return np.round(out).astype(np.uint8)


def luminance(rgb: np.ndarray) -> np.ndarray:
    return np.asarray(rgb, dtype=np.float64)[..., :3] @ LUMINANCE


def relative_error(test: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """|L_test - L_ref| / (L_ref + eps) per pixel, L the luminance."""
    lt, lr = luminance(test), luminance(reference)
    return np.abs(lt - lr) / (np.abs(lr) + REL_ERROR_EPS)


def flip_map(test: np.ndarray, reference: np.ndarray) -> tuple[np.ndarray, float]:
    """HDR-FLIP (flip-evaluator) of test against reference: (magma uint8 map, mean FLIP)."""
    import flip_evaluator as flip

    ref = np.ascontiguousarray(np.maximum(np.nan_to_num(reference), 0), dtype=np.float32)
    tst = np.ascontiguousarray(np.maximum(np.nan_to_num(test), 0), dtype=np.float32)
    error_map, mean, _ = flip.evaluate(ref, tst, "HDR", applyMagma=True)
    return np.round(np.clip(error_map, 0, 1) * 255).astype(np.uint8), float(mean)


def img(uri: str, alt: str, cls: str = "px") -> str:
    return f'<img class="{cls}" src="{uri}" alt="{esc(alt)}">'


def preview(rgb: np.ndarray, alt: str) -> str:
    return img(png_uri(tonemap_to_srgb8(rgb)), alt)


def colorbar(lo: str, hi: str, table: np.ndarray = MAGMA, label: str = "") -> str:
    stops = "".join(f'<stop offset="{i / (len(table) - 1):.3f}" stop-color="rgb'
                    f'({int(r)},{int(g)},{int(b)})"/>' for i, (r, g, b) in enumerate(table))
    gid = f"cb{zlib.crc32(f'{lo}|{hi}|{label}|{len(table)}'.encode())}"
    return (f'<svg width="192" height="30" font-size="10" font-family="system-ui,sans-serif">'
            f'<defs><linearGradient id="{gid}">{stops}</linearGradient></defs>'
            f'<rect x="0" y="0" width="192" height="10" fill="url(#{gid})"/>'
            f'<text x="0" y="22">{esc(lo)}</text><text x="96" y="22" text-anchor="middle">'
            f'{esc(label)}</text><text x="192" y="22" text-anchor="end">{esc(hi)}</text></svg>')
