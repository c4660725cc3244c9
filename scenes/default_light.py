"""Light for scenes that have none: a built-in uniform environment (``--env constant[:RGB]``).

A glTF file without an environment, emissive material or directional light renders black; the
loader then gives it a uniform white sky and says so, rather than a black image in silence.
"""

from __future__ import annotations

import math

import numpy as np

from scenes.errors import InputError
from scenes.model import EnvMap, Scene

CONSTANT = "constant"
# Small: a uniform map needs no resolution, and env NEE's alias table stays tiny.
_WIDTH, _HEIGHT = 8, 4


def is_constant_spec(spec: object) -> bool:
    s = str(spec)
    return s == CONSTANT or s.startswith(CONSTANT + ":")


def constant_env(spec: str) -> EnvMap:
    """``constant`` (radiance 1), ``constant:R`` (grey) or ``constant:R,G,B`` (linear)."""
    _, _, values = str(spec).partition(":")
    try:
        rgb = [float(v) for v in values.split(",")] if values else [1.0]
    except ValueError:
        rgb = []
    if len(rgb) == 1:
        rgb *= 3
    if len(rgb) != 3 or not all(math.isfinite(v) and v >= 0.0 for v in rgb):
        raise InputError(None, f"--env {spec}: expected constant, constant:R or constant:R,G,B "
                               "with finite radiance >= 0")
    pixels = np.broadcast_to(np.float32(rgb), (_HEIGHT, _WIDTH, 3)).copy()
    return EnvMap(pixels=pixels, source=None)


def has_light(scene: Scene) -> bool:
    """An environment, a directional light, or an emissive material some instance uses."""
    if scene.env is not None or scene.lights:
        return True
    used = {scene.meshes[i.mesh].material for i in scene.instances}
    return any(scene.materials[m].is_emissive for m in used)
