"""Procedural meshes (sphere, quad, plane, card, box) and lat-long environment maps.

Meshes follow glTF: counter-clockwise front faces, uv (0, 0) at the image's top-left, tangents
along +u with ``w`` chosen so that ``w * cross(N, T)`` points to image-up (decreasing v).

Env maps follow Mitsuba's ``envmap`` orientation (docs/conventions.md): row 0 is +Y, column x is
centred at ``u = (x + 0.5) / W`` and row y sits at ``v = y / (H - 1)`` (align-corners in v), with
``d(u, v) = (sin phi sin theta, cos theta, -cos phi sin theta)``, ``phi = 2 pi u``,
``theta = pi v``: u = 0 faces -Z, 0.25 +X, 0.5 +Z, 0.75 -X. Texels are evaluated at exactly the
points the bilinear lookup interpolates, so a smooth function is reproduced up to interpolation.

Transcendentals are evaluated per row / column with ``math`` and combined with plain arithmetic,
so the bytes do not depend on numpy's SIMD math (the corpus must regenerate byte-identically).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import OpenEXR

from vpt_common.latlong import direction_from_angles
from vpt_common.latlong import direction_to_uv as direction_to_uv  # the one inverse mapping

# -- meshes ---------------------------------------------------------------------------------------


@dataclass
class MeshData:
    positions: np.ndarray  # (N, 3) float32
    normals: np.ndarray  # (N, 3) float32
    uvs: np.ndarray  # (N, 2) float32
    tangents: np.ndarray  # (N, 4) float32, w = +-1
    indices: np.ndarray  # (M, 3) uint32

    def arrays(self) -> dict[str, np.ndarray]:
        """Keyword arguments for ``GltfBuilder.add_mesh``."""
        return {"positions": self.positions, "normals": self.normals, "uvs": self.uvs,
                "tangents": self.tangents, "indices": self.indices}


def _f32(rows: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    return np.asarray(rows, dtype=np.float64).astype(np.float32)


def merge(meshes: Sequence[MeshData]) -> MeshData:
    offsets = np.cumsum([0] + [len(m.positions) for m in meshes[:-1]])
    return MeshData(
        positions=np.concatenate([m.positions for m in meshes]),
        normals=np.concatenate([m.normals for m in meshes]),
        uvs=np.concatenate([m.uvs for m in meshes]),
        tangents=np.concatenate([m.tangents for m in meshes]),
        indices=np.concatenate([m.indices + o for m, o in zip(meshes, offsets, strict=True)])
        .astype(np.uint32),
    )


def uv_sphere(radius: float = 1.0, n_lon: int = 48, n_lat: int = 24,
              uv_scale: tuple[float, float] = (1.0, 1.0)) -> MeshData:
    """Sphere with a seam at u = 0 (facing +Z) and poles at v = 0 (+Y) and v = 1 (-Y).

    ``p = r (sin t sin f, cos t, sin t cos f)`` with ``f = 2 pi u``, ``t = pi v``: seen from
    outside, u grows to the right and v downwards, so the layout is unmirrored (w = +1).
    """
    phis = [2.0 * math.pi * i / n_lon for i in range(n_lon + 1)]
    thetas = [math.pi * j / n_lat for j in range(n_lat + 1)]
    sp = np.array([math.sin(f) for f in phis])
    cp = np.array([math.cos(f) for f in phis])
    sp[-1], cp[-1] = sp[0], cp[0]  # bit-identical seam
    st = np.array([math.sin(t) for t in thetas])
    ct = np.array([math.cos(t) for t in thetas])
    st[0] = st[-1] = 0.0  # exact poles
    ct[0], ct[-1] = 1.0, -1.0
    st2, sp2 = np.meshgrid(st, sp, indexing="ij")  # (n_lat + 1, n_lon + 1)
    ct2, cp2 = np.meshgrid(ct, cp, indexing="ij")
    n = np.stack([st2 * sp2, ct2, st2 * cp2], axis=-1).reshape(-1, 3)
    t = np.stack([cp2, np.zeros_like(cp2), -sp2, np.ones_like(cp2)], axis=-1).reshape(-1, 4)
    j, i = np.meshgrid(np.arange(n_lat + 1), np.arange(n_lon + 1), indexing="ij")
    uv = np.stack([i / n_lon * uv_scale[0], j / n_lat * uv_scale[1]], axis=-1).reshape(-1, 2)
    tris = []
    row = n_lon + 1
    for jj in range(n_lat):
        for ii in range(n_lon):
            a, c = jj * row + ii, jj * row + ii + 1
            b, d = a + row, c + row
            if jj > 0:  # the top ring's first triangle collapses onto the pole
                tris.append((a, b, c))
            if jj < n_lat - 1:
                tris.append((c, b, d))
    return MeshData(_f32(n * radius), _f32(n), _f32(uv), _f32(t),
                    np.array(tris, dtype=np.uint32))


def quad_from_frame(center: Sequence[float], right: Sequence[float], up: Sequence[float],
                    uv_rect: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)) -> MeshData:
    """Rectangle ``center +- right +- up`` facing ``cross(right, up)``; ``right`` and ``up`` are
    orthogonal half-extents. ``uv_rect = (u0, v0, u1, v1)`` maps the top-left corner (+up, -right)
    to (u0, v0) and the bottom-right to (u1, v1); a reversed range mirrors the layout and gives
    tangent w = -1."""
    c, r, u = (np.asarray(x, dtype=np.float64) for x in (center, right, up))
    u0, v0, u1, v1 = uv_rect
    nrm = np.cross(r, u)
    nrm /= math.sqrt(float(nrm @ nrm))
    su, sv = math.copysign(1.0, u1 - u0), math.copysign(1.0, v1 - v0)
    t = r / math.sqrt(float(r @ r)) * su  # T points along +u
    w = su * sv  # cross(N, r_hat) = up_hat; image-up is +up_hat when v grows downwards
    pos = [c - r + u, c + r + u, c - r - u, c + r - u]  # TL, TR, BL, BR
    uvs = [(u0, v0), (u1, v0), (u0, v1), (u1, v1)]
    return MeshData(_f32(pos), _f32([nrm] * 4), _f32(uvs), _f32([[*t, w]] * 4),
                    np.array([(0, 2, 3), (0, 3, 1)], dtype=np.uint32))


def quad(width: float = 1.0, height: float = 1.0,
         uv_rect: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)) -> MeshData:
    """Rectangle in the XY plane centred at the origin, facing +Z (towards a default camera)."""
    return quad_from_frame((0, 0, 0), (width / 2, 0, 0), (0, height / 2, 0), uv_rect)


def card(width: float = 1.0, height: float = 1.0) -> MeshData:
    """A standing card: an XY quad facing +Z with its bottom edge on y = 0 (pivot at the foot)."""
    return quad_from_frame((0, height / 2, 0), (width / 2, 0, 0), (0, height / 2, 0))


def plane(size_x: float = 1.0, size_z: float = 1.0, uv_scale: float = 1.0) -> MeshData:
    """Floor in the XZ plane facing +Y; u grows along +X, v along +Z (image top is far, -Z)."""
    return quad_from_frame((0, 0, 0), (size_x / 2, 0, 0), (0, 0, -size_z / 2),
                           (0.0, 0.0, uv_scale, uv_scale))


# (normal axis, sign) -> (right, up) unit vectors with cross(right, up) = sign * axis
_BOX_FACES = {
    (0, 1): ((0, 0, -1), (0, 1, 0)), (0, -1): ((0, 0, 1), (0, 1, 0)),
    (1, 1): ((1, 0, 0), (0, 0, -1)), (1, -1): ((1, 0, 0), (0, 0, 1)),
    (2, 1): ((1, 0, 0), (0, 1, 0)), (2, -1): ((-1, 0, 0), (0, 1, 0)),
}


def box_face(size: Sequence[float], axis: int, side: int, inward: bool = False) -> MeshData:
    """One face of an origin-centred box: the face on the ``side`` (+-1) of ``axis``, facing out
    (or in, for rooms)."""
    half = np.asarray(size, dtype=np.float64) / 2
    facing = -side if inward else side
    r, u = (np.asarray(v, dtype=np.float64) * half for v in _BOX_FACES[(axis, facing)])
    center = np.zeros(3)
    center[axis] = side * half[axis]
    return quad_from_frame(center, r, u)


def box(size: Sequence[float] = (1.0, 1.0, 1.0), inward: bool = False) -> MeshData:
    """Origin-centred box, 24 vertices (flat normals); ``inward`` faces it into the box."""
    return merge([box_face(size, a, s, inward) for a in range(3) for s in (1, -1)])


# -- environment maps -----------------------------------------------------------------------------


def uv_to_direction(u: float, v: float) -> np.ndarray:
    """The mapping of ``vpt_common.latlong`` at one point, its trigonometry with ``math``."""
    phi, theta = 2.0 * math.pi * u, math.pi * v
    return direction_from_angles(math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta))


def env_texel_uv(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(u of each column, v of each row) at the points the envmap lookup interpolates."""
    return (np.arange(width) + 0.5) / width, np.arange(height) / (height - 1)


def env_directions(width: int, height: int) -> np.ndarray:
    """(H, W, 3) float64 direction of every texel's lookup point."""
    us, vs = env_texel_uv(width, height)
    sp = np.array([math.sin(2 * math.pi * u) for u in us])
    cp = np.array([math.cos(2 * math.pi * u) for u in us])
    st = np.array([math.sin(math.pi * v) for v in vs])
    ct = np.array([math.cos(math.pi * v) for v in vs])
    return direction_from_angles(sp[None, :], cp[None, :], st[:, None], ct[:, None])


def env_uniform(width: int, height: int, rgb: Sequence[float] = (1.0, 1.0, 1.0)) -> np.ndarray:
    return np.broadcast_to(_f32(rgb), (height, width, 3)).copy()


def env_onehot(width: int, height: int, x: int, y: int,
               rgb: Sequence[float] = (1.0, 0.5, 0.25)) -> np.ndarray:
    """Black map with one texel lit; unequal channels also pin the EXR channel order."""
    env = np.zeros((height, width, 3), dtype=np.float32)
    env[y, x] = rgb
    return env


def env_ramp(width: int, height: int) -> np.ndarray:
    """R = u (texel-centred, wraps at u = 0 / -Z), G = v (0 at +Y, 1 at -Y), B = 0."""
    us, vs = env_texel_uv(width, height)
    env = np.zeros((height, width, 3), dtype=np.float64)
    env[..., 0] = us[None, :]
    env[..., 1] = vs[:, None]
    return env.astype(np.float32)


def _smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def env_sky(width: int, height: int, sun_uv: tuple[float, float] = (0.6, 0.3),
            sun_radius_deg: float = 2.5, sun_radiance: float = 4000.0,
            zenith: Sequence[float] = (0.12, 0.25, 0.65),
            horizon: Sequence[float] = (0.75, 0.82, 0.95),
            ground: Sequence[float] = (0.09, 0.08, 0.07)) -> np.ndarray:
    """Sky gradient above the horizon, dark ground below, a soft glow and a small hard sun disc.

    With the defaults the dynamic range (max / min texel luminance) is well above 1e4, the kind of
    map where environment importance sampling matters.
    """
    d = env_directions(width, height)
    y = d[..., 1]
    s = uv_to_direction(*sun_uv)
    cos_sun = d[..., 0] * s[0] + d[..., 1] * s[1] + d[..., 2] * s[2]
    t = np.sqrt(np.clip(y, 0.0, 1.0))[..., None]
    sky = (1.0 - t) * np.asarray(horizon) + t * np.asarray(zenith)
    g = _smoothstep(-0.08, 0.0, y)[..., None]  # short blend so the horizon is not a step
    env = g * sky + (1.0 - g) * np.asarray(ground)
    glow = np.clip(cos_sun, 0.0, 1.0)
    for _ in range(6):  # glow = cos^64 by repeated squaring: no pow(), exact arithmetic
        glow = glow * glow
    env = env + glow[..., None] * np.array([2.0, 1.7, 1.2])
    disc = cos_sun >= math.cos(math.radians(sun_radius_deg))
    env[disc] = sun_radiance * np.array([1.0, 0.93, 0.82])
    return env.astype(np.float32)


def write_env_map(path: Path, rgb: np.ndarray) -> None:
    """A corpus environment map: float32 RGB scanline EXR, ZIP compressed, one interleaved
    ``RGB`` channel (what Mitsuba's ``envmap`` reads). Not vpt_common.exr.write_exr, whose
    separate R, G, B channels would change every corpus map's bytes."""
    arr = np.ascontiguousarray(rgb, dtype=np.float32)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    OpenEXR.File(header, {"RGB": arr}).write(str(path))
