"""Small rigid-transform helpers for placing glTF nodes (cameras look and lights shine along -Z).

Everything here uses Python's ``math`` on scalars rather than numpy ufuncs so the numbers written
into the glTF JSON do not depend on numpy's SIMD code paths (the corpus must be byte-reproducible).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]  # glTF order: x, y, z, w


def _sub(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normalize(a: Sequence[float]) -> Vec3:
    n = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    return (a[0] / n, a[1] / n, a[2] / n)


def quat_from_basis(x: Vec3, y: Vec3, z: Vec3) -> Quat:
    """Unit quaternion of the rotation whose matrix has columns x, y, z (orthonormal, det +1)."""
    m00, m11, m22 = x[0], y[1], z[2]
    tr = m00 + m11 + m22
    # Shepperd's method: branch on the largest diagonal term for numerical stability.
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = ((y[2] - z[1]) / s, (z[0] - x[2]) / s, (x[1] - y[0]) / s, 0.25 * s)
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        q = (0.25 * s, (y[0] + x[1]) / s, (z[0] + x[2]) / s, (y[2] - z[1]) / s)
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        q = ((y[0] + x[1]) / s, 0.25 * s, (z[1] + y[2]) / s, (z[0] - x[2]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        q = ((z[0] + x[2]) / s, (z[1] + y[2]) / s, 0.25 * s, (x[1] - y[0]) / s)
    if q[3] < 0.0:  # canonical sign, so equal rotations print equal
        q = (-q[0], -q[1], -q[2], -q[3])
    return q


def facing(forward: Sequence[float], up: Sequence[float] = (0.0, 1.0, 0.0)) -> Quat:
    """Rotation taking local -Z to ``forward`` and local +Y as close to ``up`` as possible."""
    f = normalize(forward)
    if abs(f[0] * up[0] + f[1] * up[1] + f[2] * up[2]) > 0.999:
        up = (0.0, 0.0, -1.0) if f[1] < 0.0 else (0.0, 0.0, 1.0)
    x = normalize(_cross(f, up))
    y = _cross(x, f)
    z = (-f[0], -f[1], -f[2])
    return quat_from_basis(x, y, z)


def look_at(
    eye: Sequence[float], target: Sequence[float], up: Sequence[float] = (0.0, 1.0, 0.0)
) -> tuple[Vec3, Quat]:
    """(translation, rotation) of a camera node at ``eye`` looking at ``target``."""
    return (float(eye[0]), float(eye[1]), float(eye[2])), facing(_sub(target, eye), up)


def axis_angle(axis: Sequence[float], degrees: float) -> Quat:
    a = normalize(axis)
    h = math.radians(degrees) * 0.5
    s = math.sin(h)
    return (a[0] * s, a[1] * s, a[2] * s, math.cos(h))


def trs_matrix(
    translation: Sequence[float] = (0.0, 0.0, 0.0),
    rotation: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
    scale: Sequence[float] = (1.0, 1.0, 1.0),
) -> list[list[float]]:
    """Row-major 4x4 ``T @ R @ S`` (glTF's TRS order), as nested lists."""
    x, y, z, w = rotation
    r = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    m = [[r[i][j] * scale[j] for j in range(3)] + [float(translation[i])] for i in range(3)]
    return [*m, [0.0, 0.0, 0.0, 1.0]]
