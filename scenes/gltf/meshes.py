"""Meshes: primitives (triangles, strips, fans) into the scene model's meshes and instances,
with their attributes checked and the normals glTF leaves to the reader."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from scenes.gltf.accessors import _NORMALIZE_DIVISOR
from scenes.gltf.limits import MAX_TRIANGLES
from scenes.gltf.reader import GltfReader
from scenes.model import (
    Instance,
    Material,
    Mesh,
    TextureRef,
)
from scenes.tangents import uv_tangents


class MeshReader(GltfReader):
    """Meshes and their instances: primitives, attributes, normals, tangents."""

    def _add_instances(self, mesh_index: Any, node_index: int, to_world: np.ndarray) -> None:
        if abs(np.linalg.det(to_world[:3, :3])) < 1e-30:
            warnings.warn(
                f"{self.path}: node {node_index} has a singular transform; its mesh is skipped",
                stacklevel=4,
            )
            return
        if mesh_index not in self._meshes:
            self._meshes[mesh_index] = self._load_mesh(mesh_index, node_index)
        for ours in self._meshes[mesh_index]:
            self.scene.instances.append(Instance(mesh=ours, to_world=to_world.copy()))

    def _load_mesh(self, mesh_index: int, node_index: int) -> list[int]:
        mesh = self._item("meshes", mesh_index, f"node {node_index}")
        name = mesh.get("name") or f"mesh{mesh_index}"
        if any(w != 0 for w in mesh.get("weights", [])):
            self._warn(f"mesh {mesh_index} ({name}): morph target weights ignored")
        ours: list[int] = []
        for p, prim in enumerate(mesh.get("primitives", [])):
            label = f"mesh {mesh_index} ({name}) primitive {p}"
            ours.append(len(self.scene.meshes))
            self.scene.meshes.append(self._load_primitive(prim, f"{name}/{p}", label))
        return ours

    def _load_primitive(self, prim: dict[str, Any], name: str, label: str) -> Mesh:
        mode = prim.get("mode", 4)
        if mode not in (4, 5, 6):
            raise self._error(f"{label}: primitive mode {mode} unsupported (triangles: 4, and "
                              "strips 5 and fans 6, which become triangles); points and lines "
                              "have no surface to trace")
        attrs = prim.get("attributes", {})
        if "POSITION" not in attrs:
            raise self._error(f"{label}: no POSITION attribute")
        positions = self._accessor(attrs["POSITION"], f"{label} POSITION", 3, "POSITION")
        n = len(positions)
        if not np.all(np.isfinite(positions)):
            bad = int(np.argmax(~np.all(np.isfinite(positions), axis=1)))
            raise self._error(f"{label}: non-finite (NaN or Inf) position at vertex {bad}")
        self._check_bounds(attrs["POSITION"], positions, label)

        if "indices" in prim:
            flat = self._accessor(
                prim["indices"], f"{label} indices", 1, index_buffer=True
            )[:, 0]
        else:
            flat = np.arange(n, dtype=np.uint32)
        if mode != 4:
            flat = _strip_or_fan(flat, mode)
        if len(flat) % 3 != 0:
            raise self._error(f"{label}: {len(flat)} indices is not a multiple of 3")
        if len(flat) // 3 > MAX_TRIANGLES:
            raise self._error(f"{label}: {len(flat) // 3} triangles exceed {MAX_TRIANGLES}")
        if len(flat) and int(flat.max()) >= n:
            first = int(np.argmax(flat >= n))
            raise self._error(
                f"{label}: index {int(flat[first])} at position {first} out of bounds "
                f"({n} vertices)"
            )
        indices = flat.astype(np.uint32).reshape(-1, 3)

        def optional(attr: str, comps: int | tuple[int, ...]) -> np.ndarray | None:
            if attr not in attrs:
                return None
            values = self._accessor(attrs[attr], f"{label} {attr}", comps, attr)
            if len(values) != n:
                raise self._error(f"{label}: {attr} has {len(values)} entries, POSITION has {n}")
            if not np.all(np.isfinite(values)):
                raise self._error(f"{label}: non-finite (NaN or Inf) values in {attr}")
            return values

        normals = optional("NORMAL", 3)
        if normals is None:
            normals = smooth_normals(positions, indices)
        else:
            normals = self._repair_zero_normals(normals, positions, indices, label)
        texcoords = optional("TEXCOORD_0", 2)
        texcoords1 = optional("TEXCOORD_1", 2)
        tangents = optional("TANGENT", 4)
        colors = optional("COLOR_0", (3, 4))
        if colors is not None and colors.shape[1] == 3:  # RGB: opaque
            colors = np.concatenate([colors, np.ones((n, 1), np.float32)], axis=1)
        self._ignored_attributes(attrs, label)
        material = self._material(prim.get("material"), label)
        for slot, ref in _texture_slots(self.scene.materials[material]):
            if ref.texcoord == 1 and texcoords1 is None:
                raise self._error(f"{label}: the {slot} texture reads TEXCOORD_1, which the "
                                  "primitive does not have")
        if tangents is None and self.scene.materials[material].normal_texture is not None:
            tangents = uv_tangents(positions, normals, indices, texcoords)
        if prim.get("targets"):
            self._warn(f"{label}: morph targets ignored")
        return Mesh(
            name=name,
            positions=positions,
            indices=indices,
            material=material,
            normals=normals,
            texcoords=texcoords,
            tangents=tangents,
            texcoords1=texcoords1,
            colors=colors,
        )

    def _check_bounds(self, index: int, positions: np.ndarray, label: str) -> None:
        """POSITION's min / max, where given, must be the data's (glTF-Validator's
        ACCESSOR_MIN_MISMATCH / MAX_MISMATCH): a mismatch means the data is not what was
        written. Compared after dequantization, with float32 rounding allowed for."""
        acc = self.doc["accessors"][index]
        if not len(positions) or not ("min" in acc and "max" in acc):
            return
        ctype = acc.get("componentType")
        divisor = _NORMALIZE_DIVISOR.get(ctype, 1.0) if acc.get("normalized") else 1.0
        for key, actual in (("min", positions.min(axis=0)), ("max", positions.max(axis=0))):
            declared = self._vector(acc[key], 3, f"{label} POSITION {key}") / divisor
            tolerance = 1e-5 * (1.0 + np.abs(declared)) + (1.0 / divisor if divisor != 1 else 0)
            if np.any(np.abs(declared - actual) > tolerance):
                raise self._error(f"{label}: POSITION accessor {index} declares {key} "
                                  f"{list(acc[key])}, the data's is {actual.tolist()}")

    def _ignored_attributes(self, attrs: dict[str, Any], label: str) -> None:
        """Attributes neither renderer reads, named with what the image lacks."""
        extra = sorted(a for a in attrs if a.startswith(("TEXCOORD_", "COLOR_"))
                       and a not in ("TEXCOORD_0", "TEXCOORD_1", "COLOR_0"))
        if extra:
            self._warn(f"{label}: attribute(s) {', '.join(extra)} ignored (no material reads "
                       "them in glTF 2.0 core)")
        skin = sorted(a for a in attrs if a.startswith(("JOINTS_", "WEIGHTS_")))
        if skin:
            self._warn(f"{label}: {', '.join(skin)} ignored: skinning is not applied, the mesh "
                       "is drawn in its bind pose")

    def _repair_zero_normals(self, normals: np.ndarray, positions: np.ndarray,
                             indices: np.ndarray, label: str) -> np.ndarray:
        """glTF requires unit normals; a zero-length one would interpolate to a zero shading
        normal on a triangle whose three are all zero, which both renderers shade black without
        a NaN ever reaching a sample (found by `vpt stress`). Such vertices take the
        area-weighted normal, with a warning."""
        zero = np.linalg.norm(normals.astype(np.float64), axis=1) < 1e-12
        if not zero.any():
            return normals
        self._warn(f"{label}: {int(zero.sum())} zero-length NORMAL(s) replaced by the "
                   "area-weighted vertex normal")
        fixed = normals.copy()
        fixed[zero] = smooth_normals(positions, indices)[zero]
        return fixed


def _strip_or_fan(flat: np.ndarray, mode: int) -> np.ndarray:
    """TRIANGLE_STRIP (5) or TRIANGLE_FAN (6) indices as a triangle list, glTF's winding: strip
    triangle i is (i, i+1, i+2) for even i and (i+1, i, i+2) for odd i; fan i is (i+1, i+2, 0)."""
    n = max(len(flat) - 2, 0)
    i = np.arange(n)
    if mode == 5:
        odd = i % 2 == 1
        tri = np.stack([np.where(odd, i + 1, i), np.where(odd, i, i + 1), i + 2], axis=1)
    else:
        tri = np.stack([i + 1, i + 2, np.zeros_like(i)], axis=1)
    return flat[tri.reshape(-1)] if n else flat[:0]


def _texture_slots(m: Material) -> list[tuple[str, TextureRef]]:
    slots = (("baseColor", m.base_color_texture), ("metallicRoughness",
             m.metallic_roughness_texture), ("normal", m.normal_texture),
             ("emissive", m.emissive_texture))
    return [(name, ref) for name, ref in slots if ref is not None]


def smooth_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals; vertices on no (non-degenerate) triangle get +Z."""
    p = positions.astype(np.float64)
    tri = indices.astype(np.int64)
    face = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])  # |face| = 2 area
    acc = np.zeros_like(p)
    for k in range(3):
        np.add.at(acc, tri[:, k], face)
    length = np.linalg.norm(acc, axis=1, keepdims=True)
    normals = np.where(length > 0.0, acc / np.where(length > 0.0, length, 1.0), [0.0, 0.0, 1.0])
    return normals.astype(np.float32)
