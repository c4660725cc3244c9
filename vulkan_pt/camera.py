"""Camera matrices for the raygen shader: camera-to-world and the inverse projection.

The projection is OpenGL-style (right-handed camera looking along -Z, y up in NDC); raygen maps
pixel (x, y) to NDC (2u - 1, 1 - 2v), so row 0 is the top of the image, as in Mitsuba.
"""

from __future__ import annotations

import math

import numpy as np

from scenes.model import Camera


def perspective(yfov: float, aspect: float, znear: float, zfar: float = 1e4) -> np.ndarray:
    f = 1.0 / math.tan(0.5 * yfov)
    p = np.zeros((4, 4))
    p[0, 0] = f / aspect
    p[1, 1] = f
    p[2, 2] = (zfar + znear) / (znear - zfar)
    p[2, 3] = 2.0 * zfar * znear / (znear - zfar)
    p[3, 2] = -1.0
    return p


def glsl_mat4(m: np.ndarray) -> np.ndarray:
    """A row-major numpy 4x4 as the 16 floats of a GLSL mat4 (column-major)."""
    return np.ascontiguousarray(np.asarray(m, dtype=np.float64).T.reshape(16), dtype=np.float32)


def camera_matrices(camera: Camera, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(camera_to_world, inv_proj) as GLSL mat4 float arrays."""
    aspect = width / height
    proj = perspective(camera.yfov, aspect, max(camera.znear, 1e-6))
    return glsl_mat4(camera.to_world), glsl_mat4(np.linalg.inv(proj))
