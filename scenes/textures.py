"""Procedural 8-bit textures (top row first, as glTF stores them): colour patterns, alpha masks,
tangent-space normal maps and metallic-roughness maps. Arithmetic and sqrt only, so the bytes are
the same on every machine."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def _u8(x: np.ndarray) -> np.ndarray:
    return np.clip(np.round(x * 255.0), 0, 255).astype(np.uint8)


def _pixel_centres(size: int) -> tuple[np.ndarray, np.ndarray]:
    """(s, t) in [0, 1) of each texel centre: s across (column), t down (row)."""
    c = (np.arange(size) + 0.5) / size
    t, s = np.meshgrid(c, c, indexing="ij")
    return s, t


def checker(size: int, n: int, c0: Sequence[float], c1: Sequence[float]) -> np.ndarray:
    """n x n checker of two sRGB-encoded colours (values in [0, 1]); RGB or RGBA by length."""
    s, t = _pixel_centres(size)
    odd = ((np.floor(s * n) + np.floor(t * n)) % 2 == 1)[..., None]
    return _u8(np.where(odd, np.asarray(c1), np.asarray(c0)))


def quadrant_f(size: int = 64) -> np.ndarray:
    """Quadrant colours (TL red, TR green, BL blue, BR yellow) under a black "F": no symmetry
    survives a flip or rotation, so any uv / camera / winding mistake shows."""
    s, t = _pixel_centres(size)
    rgb = np.zeros((size, size, 3))
    rgb[(s < 0.5) & (t < 0.5)] = (0.85, 0.1, 0.1)
    rgb[(s >= 0.5) & (t < 0.5)] = (0.1, 0.75, 0.15)
    rgb[(s < 0.5) & (t >= 0.5)] = (0.1, 0.2, 0.85)
    rgb[(s >= 0.5) & (t >= 0.5)] = (0.9, 0.85, 0.1)
    stem = (s >= 0.3) & (s < 0.42) & (t >= 0.18) & (t < 0.82)
    top = (s >= 0.3) & (s < 0.74) & (t >= 0.18) & (t < 0.30)
    mid = (s >= 0.3) & (s < 0.62) & (t >= 0.44) & (t < 0.55)
    rgb[stem | top | mid] = (0.02, 0.02, 0.02)
    return _u8(rgb)


def circle_holes(size: int, n: int, radius: float, c0: Sequence[float],
                 c1: Sequence[float]) -> np.ndarray:
    """RGBA checker with fully transparent round holes (alpha 0) in each of n x n cells: a
    MASK test pattern whose alpha is binary, so the cut-off edge is sharp."""
    rgb = checker(size, n, c0, c1).astype(np.float64) / 255.0
    s, t = _pixel_centres(size)
    fs, ft = (s * n) % 1.0 - 0.5, (t * n) % 1.0 - 0.5
    alpha = (fs * fs + ft * ft >= radius * radius).astype(np.float64)
    return _u8(np.concatenate([rgb, alpha[..., None]], axis=-1))


def alpha_gradient(size: int, rgb: Sequence[float], a_left: float, a_right: float,
                   hole_radius: float = 0.2) -> np.ndarray:
    """RGBA with alpha ramping linearly across s and a transparent centred disc: a BLEND test
    pattern (partial coverage everywhere but the hole)."""
    s, t = _pixel_centres(size)
    alpha = a_left + (a_right - a_left) * s
    alpha = np.where((s - 0.5) ** 2 + (t - 0.5) ** 2 < hole_radius ** 2, 0.0, alpha)
    colour = np.broadcast_to(np.asarray(rgb, dtype=np.float64), (size, size, 3))
    return _u8(np.concatenate([colour, alpha[..., None]], axis=-1))


def dome_normal_map(size: int = 64, radius: float = 0.42, strength: float = 1.0) -> np.ndarray:
    """Tangent-space normal map (RGB, linear) of one spherical dome per tile, glTF convention:
    +X right (+s), +Y up (towards decreasing t), +Z out of the surface. ``strength`` scales the
    tilt; the pattern is mirror-symmetric in s and in t."""
    s, t = _pixel_centres(size)
    x, y = (s - 0.5) / radius, (0.5 - t) / radius  # y is image-up
    r2 = x * x + y * y
    inside = r2 < 1.0
    z = np.sqrt(np.clip(1.0 - r2, 0.0, 1.0))
    n = np.stack([np.where(inside, x * strength, 0.0), np.where(inside, y * strength, 0.0),
                  np.where(inside, z, 1.0)], axis=-1)
    n /= np.sqrt((n * n).sum(axis=-1, keepdims=True))
    return _u8(n * 0.5 + 0.5)


def metallic_roughness_checker(size: int, n: int, rough: tuple[float, float],
                               metal: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """glTF metallicRoughness texture (linear): G = roughness, B = metallic, R unused (0)."""
    s, t = _pixel_centres(size)
    odd = (np.floor(s * n) + np.floor(t * n)) % 2 == 1
    out = np.zeros((size, size, 3))
    out[..., 1] = np.where(odd, rough[1], rough[0])
    out[..., 2] = np.where(odd, metal[1], metal[0])
    return _u8(out)


def stripes(size: int, n: int, c0: Sequence[float], c1: Sequence[float]) -> np.ndarray:
    """n vertical stripes alternating two sRGB-encoded colours."""
    s, _ = _pixel_centres(size)
    odd = (np.floor(s * n) % 2 == 1)[..., None]
    return _u8(np.where(odd, np.asarray(c1), np.asarray(c0)))
