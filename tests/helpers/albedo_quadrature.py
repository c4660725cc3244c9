"""Directional albedo of the glTF BRDF by deterministic quadrature (numpy, independent of Mitsuba
and of the plugin), and the expected image of a sphere under a uniform unit environment."""

from __future__ import annotations

import math

import numpy as np


def gltf_f(v, wl, n, c, m, r) -> np.ndarray:
    """docs/conventions.md's BRDF (no cosine) for unit v, wl, n and roughness r, any frame."""
    a = min(max(r * r, 1e-4), 1.0)
    nl, nv = wl @ n, v @ n
    h = (v + wl) / np.linalg.norm(v + wl)
    nh, vh = h @ n, abs(v @ h)
    c = np.asarray(c, dtype=np.float64)
    f0 = 0.04 * (1 - m) + c * m
    F = f0 + (1 - f0) * (1 - vh) ** 5
    D = a * a / (math.pi * (nh * nh * (a * a - 1) + 1) ** 2)
    Vis = 0.5 / (
        nl * math.sqrt(nv * nv * (1 - a * a) + a * a)
        + nv * math.sqrt(nl * nl * (1 - a * a) + a * a)
    )
    return (1 - F) * c * (1 - m) / math.pi + F * D * Vis


def brdf(nv: float, wl: np.ndarray, c: float, m: float, a: float) -> np.ndarray:
    """docs/conventions.md's f(v, l) for n = +z, v in the xz plane, l (..., 3) unit, grey c."""
    v = np.array([math.sqrt(max(0.0, 1.0 - nv * nv)), 0.0, nv])
    nl = wl[..., 2]
    h = wl + v
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    nh, vh = h[..., 2], np.abs(h @ v)
    f0 = 0.04 * (1 - m) + c * m
    F = f0 + (1 - f0) * (1 - vh) ** 5
    a2 = a * a
    D = a2 / (math.pi * (nh * nh * (a2 - 1) + 1) ** 2)
    Vis = 0.5 / (nl * np.sqrt(nv * nv * (1 - a2) + a2) + nv * np.sqrt(nl * nl * (1 - a2) + a2))
    return (1 - F) * c * (1 - m) / math.pi + F * D * Vis


def directional_albedo(nv: float, c: float, m: float, a: float, n: int = 192) -> float:
    """Integral over the hemisphere of f (n.l) dl: Gauss-Legendre in cos(theta), uniform phi."""
    x, w = np.polynomial.legendre.leggauss(n)
    mu, wmu = 0.5 * (x + 1.0), 0.5 * w
    phi = (np.arange(2 * n) + 0.5) * (2 * math.pi / (2 * n))
    s = np.sqrt(1 - mu * mu)
    wl = np.stack(
        [
            s[:, None] * np.cos(phi)[None],
            s[:, None] * np.sin(phi)[None],
            np.broadcast_to(mu[:, None], (n, 2 * n)),
        ],
        axis=-1,
    )
    f = brdf(nv, wl, c, m, a)
    return float(np.sum(f * mu[:, None] * wmu[:, None]) * (2 * math.pi / (2 * n)))


def sphere_view_cosines(
    width: int, height: int, yfov: float, distance: float, sub: int = 4
) -> np.ndarray:
    """(H, W, sub*sub) cos(view angle) at the unit sphere hit of each sub-pixel ray of a camera at
    (0, 0, distance) looking at the origin; NaN for rays that miss."""
    t = math.tan(0.5 * yfov)
    aspect = width / height
    j = (np.arange(sub) + 0.5) / sub
    xs = (np.arange(width)[:, None] + j[None]).reshape(-1) / width
    ys = (np.arange(height)[:, None] + j[None]).reshape(-1) / height
    u, v = np.meshgrid(xs, ys)
    d = np.stack([(2 * u - 1) * t * aspect, (1 - 2 * v) * t, -np.ones_like(u)], -1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    o = np.array([0.0, 0.0, distance])
    b = d @ o
    disc = b * b - (o @ o - 1.0)
    tt = -b - np.sqrt(np.where(disc > 0, disc, np.nan))
    p = o + tt[..., None] * d
    cos = -(p * d).sum(-1)
    cos = cos.reshape(height, sub, width, sub).transpose(0, 2, 1, 3).reshape(height, width, -1)
    return cos


def expected_sphere_image(cosines: np.ndarray, c: float, m: float, a: float) -> np.ndarray:
    """Mean of the directional albedo over each pixel's sub-pixel rays (NaN where any misses)."""
    table_mu = np.linspace(0.02, 1.0, 64)
    table = np.array([directional_albedo(mu, c, m, a) for mu in table_mu])
    values = np.interp(np.nan_to_num(cosines, nan=0.02), table_mu, table)
    values[~np.isfinite(cosines)] = np.nan
    return values.mean(axis=-1)
