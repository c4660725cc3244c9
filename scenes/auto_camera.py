"""Cameras a scene file does not carry: framing the scene's bounds, and look-at manifests.

``auto`` frames the world-space bounding sphere of every instanced vertex from +Z (the glTF
viewers' convention: looking along -Z, +Y up), so a file without a camera still shows all of
its geometry.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from scenes.errors import InputError
from scenes.model import Camera, Scene

AUTO_YFOV = math.radians(45.0)  # what three.js / the Khronos sample viewer open with
_EMPTY_RADIUS = 1.0  # a scene with no vertices: a unit sphere at the origin


def world_bounds(scene: Scene) -> tuple[np.ndarray, np.ndarray] | None:
    """(min, max) corners of every instance's world-space vertices; None without geometry."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for inst in scene.instances:
        p = scene.meshes[inst.mesh].positions.astype(np.float64)
        if len(p) == 0:
            continue
        m = np.asarray(inst.to_world, dtype=np.float64)
        w = p @ m[:3, :3].T + m[:3, 3]
        lo = np.minimum(lo, w.min(axis=0))
        hi = np.maximum(hi, w.max(axis=0))
    return (lo, hi) if np.all(lo <= hi) else None


def auto_camera(scene: Scene, yfov: float = AUTO_YFOV) -> Camera:
    """A camera on the +Z axis of the bounds' centre, looking along -Z, far enough that the
    box's front face (its larger half extent in x or y, plus a 10 % margin) fills the vertical
    field of view: distance = half depth + 1.1 max(hx, hy) / tan(yfov / 2)."""
    bounds = world_bounds(scene)
    if bounds is None:
        centre, half = np.zeros(3), np.full(3, _EMPTY_RADIUS)
    else:
        centre = 0.5 * (bounds[0] + bounds[1])
        half = 0.5 * (bounds[1] - bounds[0])
    extent = max(float(half[0]), float(half[1])) or float(half[2]) or _EMPTY_RADIUS
    distance = float(half[2]) + 1.1 * extent / math.tan(0.5 * yfov)
    to_world = np.eye(4)
    to_world[:3, 3] = centre + np.array([0.0, 0.0, distance])
    # The box starts at distance - hz >= 2.6 extent: a near plane at 1 % of it clips nothing.
    return Camera(to_world=to_world, yfov=yfov, znear=0.01 * extent)


def look_at_camera(eye: Sequence[float], target: Sequence[float], up: Sequence[float],
                   yfov: float, znear: float, where: object) -> Camera:
    """A camera at ``eye`` looking at ``target`` (camera -Z), ``up`` giving its +Y."""
    e, t, u = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    forward = t - e
    if not np.linalg.norm(forward) > 0.0:
        raise InputError(where, "camera eye and target coincide")
    z = -forward / np.linalg.norm(forward)
    x = np.cross(u, z)
    if not np.linalg.norm(x) > 1e-9 * np.linalg.norm(u):
        raise InputError(where, "camera up is parallel to the viewing direction")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    to_world = np.eye(4)
    to_world[:3, 0], to_world[:3, 1], to_world[:3, 2], to_world[:3, 3] = x, y, z, e
    return Camera(to_world=to_world, yfov=float(yfov), znear=float(znear))


def describe(camera: Camera) -> str:
    """One line: where it stands, where it looks, its field of view."""
    eye = camera.to_world[:3, 3]
    look = -camera.to_world[:3, 2] + 0.0  # + 0.0: no "-0" in the message
    return (f"eye ({eye[0]:.4g}, {eye[1]:.4g}, {eye[2]:.4g}) looking along "
            f"({look[0]:.3g}, {look[1]:.3g}, {look[2]:.3g}), "
            f"yfov {math.degrees(camera.yfov):.3g} deg")
