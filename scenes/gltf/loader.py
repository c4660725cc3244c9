"""glTF 2.0 reader (.gltf with external or data: buffers, and .glb) into the scene model.

Our own reader (json + numpy) so that every malformed input becomes an ``InputError`` naming
the file and the problem, and so that exactly the supported subset is accepted: triangle
primitives, metal-roughness materials, perspective cameras and directional lights."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from scenes.errors import InputError
from scenes.gltf.accessors import AccessorReader
from scenes.gltf.cameras import CameraLightReader
from scenes.gltf.container import ContainerReader
from scenes.gltf.images import ImageReader
from scenes.gltf.limits import MAX_TRIANGLES
from scenes.gltf.materials import MaterialReader
from scenes.gltf.meshes import MeshReader
from scenes.gltf.nodes import NodeReader
from scenes.model import (
    Scene,
)


def load_gltf(path: Path, strict: bool = False, camera: str | None = None) -> Scene:
    """Load the default scene (``scene`` or 0) of a .gltf / .glb file.

    ``strict`` turns warnings about ignored content (point and spot lights, unsupported optional
    extensions, skins, morph targets) into ``InputError``. ``camera``: None takes the first
    camera node (depth first), ``"auto"`` none (``Scene.camera`` stays None: the caller frames
    the scene), a number the first node carrying that glTF camera, anything else the camera
    (or camera node) of that name.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found")
    loader = _Loader(path, strict, camera)
    try:
        return loader.load()
    except InputError:
        raise
    except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as exc:
        # A safety net for structurally broken documents (wrong JSON types, missing keys) that
        # the explicit checks below do not anticipate: still a user error, never a traceback.
        raise InputError(path, f"malformed glTF ({type(exc).__name__}: {exc})") from exc


class _Loader(ContainerReader, NodeReader, CameraLightReader, MeshReader, AccessorReader,
              MaterialReader, ImageReader):
    """The reader, one concept a base: the document and GLB container, the node graph,
    cameras and lights, meshes, accessors, materials, images."""

    def load(self) -> Scene:
        self.scene.source = self.path
        self._record(self.path)
        self.doc = self._read_document()
        self._check_asset()
        self._check_extensions()
        for root, to_world in self._traverse():
            self._visit_node(root, to_world)
        self._choose_camera()
        if self.scene.triangle_count > MAX_TRIANGLES:
            raise self._error(
                f"{self.scene.triangle_count} instanced triangles exceed the limit of "
                f"{MAX_TRIANGLES}"
            )
        return self.scene

    def _visit_node(self, index: int, to_world: np.ndarray) -> None:
        node = self.doc["nodes"][index]
        if "mesh" in node:
            if "skin" in node:
                self._warn(f"node {index}: skinning ignored, the mesh is drawn in its bind pose")
            self._add_instances(node["mesh"], index, to_world)
        if "camera" in node:
            self._camera_nodes.append((index, to_world))
        light_ext = node.get("extensions", {}).get("KHR_lights_punctual")
        if light_ext is not None:
            self._light(light_ext.get("light"), index, to_world)
