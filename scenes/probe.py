"""A coarse geometric probe of what a scene's rays reach, for the coverage table.

A brute-force numpy ray caster over the scene model (no renderer involved): camera rays through
a grid of pixel centres, then, following docs/conventions.md "Path", from each camera hit one
shadow ray per directional light and per env NEE sample (vertex 0 < B) and a few bounce rays
(ray 1, traced when B >= 1), and shadow rays again from the bounce hits (vertex 1 < B). Bounce
and env directions are cosine-distributed about the side the ray came from, not the BRDF's or the
env's importance distribution: the probe asks "can a ray of this kind reach it", not "how often".
Every surface is treated as opaque (the first hit counts, alpha is not evaluated), so surfaces
seen only through a MASK hole are missed: coarse, but deterministic and cheap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from scenes.model import Scene

RAY_KINDS = ("camera", "bounce", "shadow")
_EPS = 1e-4  # ray origin offset along the geometric normal, in metres
_CHUNK = 1 << 21  # rays x triangles per batch of the intersection test


@dataclass
class Hits:
    """First hits of one batch of rays: instance (-1: miss), distance, world geometric normal of
    the front face (glTF winding, mirrored instances flipped) and whether the front was hit."""

    instance: np.ndarray  # (n,) int
    t: np.ndarray  # (n,) float
    front_normal: np.ndarray  # (n, 3)
    front: np.ndarray  # (n,) bool


@dataclass
class Probe:
    """Per ray kind, which instances were hit on their front and on their back face."""

    front: dict[str, set[int]] = field(default_factory=lambda: {k: set() for k in RAY_KINDS})
    back: dict[str, set[int]] = field(default_factory=lambda: {k: set() for k in RAY_KINDS})

    def hit(self, kind: str) -> set[int]:
        return self.front[kind] | self.back[kind]


@dataclass
class _World:
    v0: np.ndarray  # (m, 3) triangle corners in world space
    e1: np.ndarray
    e2: np.ndarray
    normal: np.ndarray  # (m, 3) unit front-face normal
    instance: np.ndarray  # (m,) int
    centre: np.ndarray  # (k, 3) bounding sphere per instance
    radius: np.ndarray  # (k,)
    tri_slices: list[slice]


def _world(scene: Scene) -> _World:
    parts, inst, centres, radii, slices, start = [], [], [], [], [], 0
    for i, instance in enumerate(scene.instances):
        mesh = scene.meshes[instance.mesh]
        m = np.asarray(instance.to_world, dtype=np.float64)
        p = mesh.positions.astype(np.float64) @ m[:3, :3].T + m[:3, 3]
        tri = p[mesh.indices.astype(np.int64)]  # (t, 3, 3)
        if np.linalg.det(m[:3, :3]) < 0:  # glTF: a mirrored instance's front faces are CW
            tri = tri[:, ::-1]
        parts.append(tri)
        inst.append(np.full(len(tri), i))
        lo, hi = p.min(axis=0), p.max(axis=0)
        centres.append(0.5 * (lo + hi))
        radii.append(0.5 * float(np.linalg.norm(hi - lo)) + 1e-6)
        slices.append(slice(start, start + len(tri)))
        start += len(tri)
    tri = np.concatenate(parts) if parts else np.zeros((0, 3, 3))
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    n = np.cross(e1, e2)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    return _World(tri[:, 0], e1, e2, n, np.concatenate(inst) if inst else np.zeros(0, int),
                  np.array(centres).reshape(-1, 3), np.array(radii), slices)


def _intersect(w: _World, origin: np.ndarray, direction: np.ndarray) -> Hits:
    n = len(origin)
    best_t = np.full(n, np.inf)
    best_tri = np.full(n, -1)
    for k, tris in enumerate(w.tri_slices):
        # Bounding-sphere cull: only rays that can reach instance k test its triangles.
        oc = w.centre[k] - origin
        along = np.einsum("ij,ij->i", oc, direction)
        miss = np.einsum("ij,ij->i", oc, oc) - along**2 > w.radius[k] ** 2
        rays = np.nonzero(~miss & (along > -w.radius[k]))[0]
        idx = np.arange(tris.start, tris.stop)
        step = max(1, _CHUNK // max(len(idx), 1))
        for s in range(0, len(rays), step):
            r = rays[s:s + step]
            t, ok = _moller_trumbore(w, idx, origin[r], direction[r])
            t = np.where(ok, t, np.inf)
            j = np.argmin(t, axis=1)
            tj = t[np.arange(len(r)), j]
            closer = tj < best_t[r]
            best_t[r[closer]] = tj[closer]
            best_tri[r[closer]] = idx[j[closer]]
    hit = best_tri >= 0
    normal = np.where(hit[:, None], w.normal[np.maximum(best_tri, 0)], 0.0)
    return Hits(np.where(hit, w.instance[np.maximum(best_tri, 0)], -1), best_t, normal,
                hit & (np.einsum("ij,ij->i", normal, direction) < 0))


def _moller_trumbore(w: _World, idx: np.ndarray, o: np.ndarray,
                     d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rays, triangles) distances and validity; two-sided (back faces are hits too)."""
    e1, e2, v0 = w.e1[idx], w.e2[idx], w.v0[idx]
    p = np.cross(d[:, None], e2)
    det = np.einsum("tk,rtk->rt", e1, p)
    inv = 1.0 / np.where(np.abs(det) < 1e-14, np.inf, det)
    s = o[:, None] - v0[None]
    u = np.einsum("rtk,rtk->rt", s, p) * inv
    q = np.cross(s, e1)
    v = np.einsum("rk,rtk->rt", d, q) * inv
    t = np.einsum("tk,rtk->rt", e2, q) * inv
    ok = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return t, ok


def camera_rays(scene: Scene, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Rays through the pixel centres of a ``width x height`` image (row 0 at the top)."""
    cam = scene.camera
    assert cam is not None
    f = math.tan(0.5 * cam.yfov)
    x = (2 * (np.arange(width) + 0.5) / width - 1) * f * width / height
    y = (1 - 2 * (np.arange(height) + 0.5) / height) * f
    gx, gy = np.meshgrid(x, y)
    local = np.stack([gx, gy, -np.ones_like(gx)], axis=-1).reshape(-1, 3)
    d = local @ cam.to_world[:3, :3].T
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.broadcast_to(cam.position, d.shape).copy(), d


def _cosine_about(normal: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One cosine-distributed direction about each unit ``normal``."""
    u1, u2 = rng.random(len(normal)), rng.random(len(normal))
    r, phi = np.sqrt(u1), 2 * np.pi * u2
    local = np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(1 - u1)], axis=1)
    helper = np.where(np.abs(normal[:, :1]) > 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    t = np.cross(helper, normal)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    b = np.cross(normal, t)
    return local[:, :1] * t + local[:, 1:2] * b + local[:, 2:] * normal


def probe(scene: Scene, spec: dict[str, bool], max_bounces: int, width: int = 32,
          height: int = 32, bounces_per_hit: int = 4, seed: int = 0) -> Probe:
    """What camera, bounce and shadow rays reach; ``spec`` says which light sources the pass
    samples (HAS_LIGHTS, ENV_NEE), as its specialization constants do."""
    rng = np.random.default_rng(seed)
    w = _world(scene)
    result = Probe()

    def trace(kind: str, o: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, Hits]:
        h = _intersect(w, o, d)
        result.front[kind].update(h.instance[h.front].tolist())
        result.back[kind].update(h.instance[(h.instance >= 0) & ~h.front].tolist())
        return o, d, h

    def shade_points(o: np.ndarray, d: np.ndarray, h: Hits) -> tuple[np.ndarray, np.ndarray]:
        """Hit points lifted off the surface, and the normal of the side the ray came from."""
        hit = h.instance >= 0
        side = np.where(h.front[hit, None], h.front_normal[hit], -h.front_normal[hit])
        return o[hit] + d[hit] * h.t[hit, None] + _EPS * side, side

    def shadows(points: np.ndarray, side: np.ndarray) -> None:
        dirs = []
        if spec.get("HAS_LIGHTS"):
            dirs += [np.broadcast_to(-light.direction, points.shape) for light in scene.lights]
        if spec.get("ENV_NEE"):
            dirs.append(_cosine_about(side, rng))
        for dd in dirs:
            dd = np.asarray(dd, dtype=np.float64)
            above = np.einsum("ij,ij->i", dd, side) > 0  # below the surface: no shadow ray
            trace("shadow", points[above], dd[above])

    o, d, h = trace("camera", *camera_rays(scene, width, height))
    if max_bounces < 1:
        return result
    points, side = shade_points(o, d, h)
    shadows(points, side)
    points, side = np.repeat(points, bounces_per_hit, 0), np.repeat(side, bounces_per_hit, 0)
    o, d, h = trace("bounce", points, _cosine_about(side, rng))
    if max_bounces >= 2:
        shadows(*shade_points(o, d, h))
    return result
