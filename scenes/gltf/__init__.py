"""glTF 2.0 reader into the scene model, one module per concept: the document and GLB container
(container), the node graph and its transforms (nodes), accessors with sparse substitution and
normalized integers (accessors), meshes (meshes), materials and texture slots (materials), images
and samplers (images), cameras and lights (cameras), their shared state (reader) and the limits
on hostile input (limits); loader composes them."""

from scenes.gltf.images import _WRAP_MODES
from scenes.gltf.limits import (
    MAX_JSON_BYTES,
    MAX_TEXTURE_PIXELS,
    MAX_TEXTURE_SIDE,
    MAX_TRIANGLES,
    MAX_ZERO_ACCESSOR_BYTES,
    ROTATION_UNIT_TOLERANCE,
    SUPPORTED_EXTENSIONS,
)
from scenes.gltf.loader import load_gltf
from scenes.gltf.meshes import smooth_normals

__all__ = [
    "MAX_JSON_BYTES",
    "MAX_TEXTURE_PIXELS",
    "MAX_TEXTURE_SIDE",
    "MAX_TRIANGLES",
    "MAX_ZERO_ACCESSOR_BYTES",
    "ROTATION_UNIT_TOLERANCE",
    "SUPPORTED_EXTENSIONS",
    "_WRAP_MODES",
    "load_gltf",
    "smooth_normals",
]
