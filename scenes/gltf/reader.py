"""The glTF reader's shared state and helpers, which every concept module builds on."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scenes.errors import InputError
from scenes.gltf_uri import decode_data_uri, is_data_uri, resolve_file_uri
from scenes.model import (
    Scene,
)


@dataclass
class GltfReader:
    """The state every part of the reader shares (the document, the scene being built) and
    the helpers every part uses: errors and warnings naming the file, checked look-ups of
    indexed objects and vectors, buffers and URIs."""

    path: Path
    strict: bool
    camera_choice: str | None = None
    doc: dict[str, Any] = field(default_factory=dict)
    glb_bin: bytes | None = None
    scene: Scene = field(default_factory=Scene)
    _buffers: dict[int, bytes] = field(default_factory=dict)
    _meshes: dict[int, list[int]] = field(default_factory=dict)  # glTF mesh -> Scene.meshes
    _materials: dict[int | None, int] = field(default_factory=dict)  # glTF -> Scene.materials
    _textures: dict[tuple[int, bool], int] = field(default_factory=dict)  # (index, srgb) -> ours
    _camera_nodes: list[tuple[int, np.ndarray]] = field(default_factory=list)  # depth first

    def _error(self, problem: str) -> InputError:
        return InputError(self.path, problem)

    def _warn(self, message: str) -> None:
        if self.strict:
            raise self._error(f"{message} (strict mode)")
        warnings.warn(f"{self.path}: {message}", stacklevel=4)

    def _record(self, file: Path) -> None:
        if file not in self.scene.files:
            self.scene.files.append(file)

    def _item(self, kind: str, index: Any, referrer: str) -> dict[str, Any]:
        items = self.doc.get(kind, [])
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(items):
            raise self._error(
                f"{referrer} refers to {kind}[{index}], out of range ({len(items)} {kind})"
            )
        item = items[index]
        if not isinstance(item, dict):
            raise self._error(f"malformed glTF: {kind}[{index}] is not an object")
        return item

    def _vector(self, value: Any, n: int, what: str) -> np.ndarray:
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape != (n,) or not np.all(np.isfinite(arr)):
            raise self._error(f"{what} must be {n} finite numbers, got {value!r}")
        return arr

    def _buffer(self, index: Any, referrer: str) -> bytes:
        if index in self._buffers:
            return self._buffers[index]
        buf = self._item("buffers", index, referrer)
        length = buf.get("byteLength")
        if not isinstance(length, int) or length < 0:
            raise self._error(f"buffer {index}: bad byteLength {length!r}")
        if "uri" in buf:
            data, _ = self._read_uri(buf["uri"], f"buffer {index}")
        elif self.glb_bin is not None and index == 0:
            data = self.glb_bin
        else:
            raise self._error(f"buffer {index} has no uri and there is no GLB binary chunk")
        if len(data) < length:
            raise self._error(f"buffer {index}: byteLength {length} but only {len(data)} bytes")
        self._buffers[index] = data
        return data

    def _read_uri(self, uri: Any, what: str) -> tuple[bytes, Path]:
        """The bytes a URI names and the file they came from (the glTF itself for data:)."""
        if not isinstance(uri, str):
            raise self._error(f"{what}: uri must be a string, got {uri!r}")
        if is_data_uri(uri):
            return decode_data_uri(uri, self.path, what), self.path
        file = resolve_file_uri(uri, self.path, what)
        if not file.is_file():
            raise InputError(file, f"{what} file not found (referenced by {self.path})")
        self._record(file)
        return file.read_bytes(), file
