"""Tangent frames for normal-mapped meshes that carry no TANGENT attribute."""

from __future__ import annotations

import numpy as np


def uv_tangents(
    positions: np.ndarray, normals: np.ndarray, indices: np.ndarray, texcoords: np.ndarray | None
) -> np.ndarray:
    """Per-vertex tangents (xyz, w = bitangent sign) from UV gradients, for normal-mapped meshes
    that carry none. glTF asks for MikkTSpace there; this simpler accumulation agrees with it on
    smooth, well-parameterised meshes, and both renderers read the same tangents from the scene
    model, so they cannot disagree. Scenes meant for normal-map validation ship their own."""
    p = positions.astype(np.float64)
    n = normals.astype(np.float64)
    idx = indices.astype(np.int64)
    tangents = np.zeros_like(p)
    bitangents = np.zeros_like(p)
    if texcoords is not None:
        uv = texcoords.astype(np.float64)
        e1 = p[idx[:, 1]] - p[idx[:, 0]]
        e2 = p[idx[:, 2]] - p[idx[:, 0]]
        d1 = uv[idx[:, 1]] - uv[idx[:, 0]]
        d2 = uv[idx[:, 2]] - uv[idx[:, 0]]
        det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
        r = np.where(np.abs(det) > 1e-20, 1.0 / np.where(det == 0, 1, det), 0.0)[:, None]
        t = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
        b = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r
        for k in range(3):
            np.add.at(tangents, idx[:, k], t)
            np.add.at(bitangents, idx[:, k], b)
    tangents -= n * np.sum(tangents * n, axis=1, keepdims=True)
    length = np.linalg.norm(tangents, axis=1, keepdims=True)
    fallback = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    fallback -= n * np.sum(fallback * n, axis=1, keepdims=True)
    tangents = np.where(length > 1e-12, tangents / np.maximum(length, 1e-30), fallback)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    sign = np.where(np.sum(np.cross(n, tangents) * bitangents, axis=1) < 0.0, -1.0, 1.0)
    return np.concatenate([tangents, sign[:, None]], axis=1).astype(np.float32)
