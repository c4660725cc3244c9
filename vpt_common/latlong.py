"""The lat-long environment mapping (docs/conventions.md), Mitsuba's ``envmap`` one.

Map frame: ``d(u, v) = (sin phi sin theta, cos theta, -cos phi sin theta)`` with ``phi = 2 pi u``,
``theta = pi v``, so u = 0 faces -Z, 0.25 +X, 0.5 +Z, 0.75 -X and v = 0 is +Y (row 0 of the map).
A map rotated by ``rotation_deg`` about +Y is looked up by rotating the world direction back
into the map frame first. Arrays of any leading shape are accepted.
"""

from __future__ import annotations

import math

import numpy as np


def _rotation(rotation_deg: float) -> tuple[float, float]:
    return math.cos(math.radians(rotation_deg)), math.sin(math.radians(rotation_deg))


def direction_from_angles(sin_phi, cos_phi, sin_theta, cos_theta,
                          rotation_deg: float = 0.0) -> np.ndarray:
    """World directions (..., 3) from the angles' sines and cosines (broadcast together).

    The trigonometry is the caller's, so that a caller that needs bytes independent of numpy's
    SIMD math (the scene corpus) can evaluate it with ``math``; what follows is plain
    arithmetic."""
    x, y, z = np.broadcast_arrays(np.multiply(sin_theta, sin_phi), cos_theta,
                                  -np.multiply(sin_theta, cos_phi))
    if rotation_deg != 0.0:
        c, s = _rotation(rotation_deg)
        x, z = c * x + s * z, -s * x + c * z
    return np.stack([x, y, z], axis=-1).astype(np.float64)


def uv_to_direction(u, v, rotation_deg: float = 0.0) -> np.ndarray:
    """Unit world directions (..., 3) of map coordinates ``u``, ``v`` (broadcast together)."""
    phi = 2 * np.pi * np.asarray(u, dtype=np.float64)
    theta = np.pi * np.asarray(v, dtype=np.float64)
    return direction_from_angles(np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta),
                                 rotation_deg)


def direction_to_uv(dirs, rotation_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) of world directions ``dirs`` (..., 3), any length (normalised here); u wraps to
    [0, 1)."""
    d = np.asarray(dirs, dtype=np.float64)
    c, s = _rotation(rotation_deg)
    x = c * d[..., 0] - s * d[..., 2]
    y = d[..., 1]
    z = s * d[..., 0] + c * d[..., 2]
    u = np.mod(np.arctan2(x, -z) / (2 * np.pi), 1.0)
    v = np.arccos(np.clip(y / np.linalg.norm(d, axis=-1), -1.0, 1.0)) / np.pi
    return u, v
