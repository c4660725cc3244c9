"""The node graph: depth-first traversal of the chosen scene and each node's local transform
(a column-major matrix, or translation x rotation x scale)."""

from __future__ import annotations

from typing import Any

import numpy as np

from scenes.gltf.limits import ROTATION_UNIT_TOLERANCE
from scenes.gltf.reader import GltfReader


class NodeReader(GltfReader):
    """The node graph of the chosen scene and each node's local transform."""

    def _traverse(self) -> list[tuple[int, np.ndarray]]:
        """Depth-first pre-order over the chosen scene: (node index, node-to-world) pairs."""
        scenes = self.doc.get("scenes", [])
        if scenes:
            scene_index = self.doc.get("scene", 0)
            roots = self._item("scenes", scene_index, "the document").get("nodes", [])
        else:
            # No scenes: render every root node rather than nothing.
            children = {c for n in self.doc.get("nodes", []) for c in n.get("children", [])}
            roots = [i for i in range(len(self.doc.get("nodes", []))) if i not in children]
        order: list[tuple[int, np.ndarray]] = []
        seen: set[int] = set()
        stack = [(r, np.eye(4), "the scene") for r in reversed(roots)]
        while stack:
            index, parent, referrer = stack.pop()
            node = self._item("nodes", index, referrer)
            if index in seen:
                raise self._error(f"node {index} has several parents or is part of a cycle")
            seen.add(index)
            to_world = parent @ self._local_matrix(node, index)
            order.append((index, to_world))
            for child in reversed(node.get("children", [])):
                stack.append((child, to_world, f"node {index}"))
        return order

    def _local_matrix(self, node: dict[str, Any], index: int) -> np.ndarray:
        if "matrix" in node and any(k in node for k in ("translation", "rotation", "scale")):
            raise self._error(f"node {index}: has both a matrix and translation / rotation / "
                              "scale (glTF allows one or the other)")
        if "matrix" in node:
            values = np.asarray(node["matrix"], dtype=np.float64)
            if values.shape != (16,):
                raise self._error(f"node {index}: matrix must have 16 numbers")
            matrix = values.reshape(4, 4).T  # glTF stores column-major
        else:
            t = self._vector(node.get("translation", [0, 0, 0]), 3, f"node {index} translation")
            q = self._vector(node.get("rotation", [0, 0, 0, 1]), 4, f"node {index} rotation")
            s = self._vector(node.get("scale", [1, 1, 1]), 3, f"node {index} scale")
            matrix = np.eye(4)
            matrix[:3, :3] = _quat_to_matrix(q, self, index) * s[None, :]
            matrix[:3, 3] = t
        if not np.all(np.isfinite(matrix)):
            raise self._error(f"node {index}: non-finite transform")
        return matrix


def _quat_to_matrix(q: np.ndarray, loader: GltfReader, node: int) -> np.ndarray:
    """Unit quaternion (x, y, z, w), glTF's order, to a 3x3 rotation matrix."""
    norm = float(np.linalg.norm(q))
    if norm < 1e-8:
        raise loader._error(f"node {node}: zero rotation quaternion")
    if abs(norm - 1.0) > ROTATION_UNIT_TOLERANCE:
        raise loader._error(f"node {node}: rotation quaternion has length {norm:.6g}, not 1")
    x, y, z, w = q / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
