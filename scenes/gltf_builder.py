"""A small glTF 2.0 writer: meshes, metal-roughness materials, PNG textures, nodes, one camera kind
and KHR_lights_punctual directional lights. Writes ``NAME.gltf`` + ``NAME.bin`` + ``NAME_*.png``.

Output is deterministic: JSON keys keep insertion order, floats go through ``round`` so tiny libm
differences do not reach the file, and PNGs carry no timestamps.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

# glTF enums
FLOAT, UINT32 = 5126, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
LINEAR = 9729
REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT = 10497, 33071, 33648
TRIANGLES = 4

_ACCESSOR_TYPE = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}
_DIGITS = 9  # decimals kept for scalar floats in the JSON


def _num(x: float) -> float:
    v = round(float(x), _DIGITS)
    return 0.0 if v == 0.0 else v  # no "-0.0" in the file


def _nums(xs: Sequence[float]) -> list[float]:
    return [_num(x) for x in xs]


@dataclass
class MaterialSpec:
    """glTF metal-roughness material; texture fields are indices returned by ``add_texture``."""

    name: str
    base_color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    base_color_texture: int | None = None
    metallic: float = 0.0
    roughness: float = 1.0
    metallic_roughness_texture: int | None = None  # B = metallic, G = roughness (linear)
    normal_texture: int | None = None
    normal_scale: float = 1.0
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)
    emissive_strength: float = 1.0  # KHR_materials_emissive_strength, written only if != 1
    emissive_texture: int | None = None
    alpha_mode: str = "OPAQUE"  # OPAQUE | MASK | BLEND
    alpha_cutoff: float = 0.5  # written only for MASK (the spec ignores it otherwise)
    double_sided: bool = False


class GltfBuilder:
    """Accumulates glTF objects and one binary buffer; ``write`` emits the files."""

    def __init__(self, generator: str = "vpt-oracle scenes/gltf_builder.py") -> None:
        self._generator = generator
        self._bin = bytearray()
        self._buffer_views: list[dict[str, Any]] = []
        self._accessors: list[dict[str, Any]] = []
        self._accessor_cache: dict[tuple[str, tuple[int, ...], bytes], int] = {}  # by role
        self._meshes: list[dict[str, Any]] = []
        self._materials: list[dict[str, Any]] = []
        self._images: list[tuple[str, np.ndarray]] = []
        self._samplers: list[dict[str, Any]] = []
        self._textures: list[dict[str, Any]] = []
        self._cameras: list[dict[str, Any]] = []
        self._lights: list[dict[str, Any]] = []
        self._nodes: list[dict[str, Any]] = []
        self._extensions: set[str] = set()

    # -- binary data ----------------------------------------------------------------------------
    def _accessor(self, role: str, data: np.ndarray, dtype: type, target: int,
                  with_bounds: bool) -> int:
        arr = np.ascontiguousarray(data, dtype=dtype)
        if arr.ndim == 1:
            arr = arr[:, None]
        count, ncomp = arr.shape
        key = (role, arr.shape, arr.tobytes())
        if key in self._accessor_cache:  # same data, same semantic: share (one sphere, N materials)
            return self._accessor_cache[key]
        while len(self._bin) % 4:  # every component here is 4 bytes: keep views 4-aligned
            self._bin.append(0)
        view = {"buffer": 0, "byteOffset": len(self._bin), "byteLength": arr.nbytes}
        view["target"] = target
        self._bin += arr.tobytes()
        self._buffer_views.append(view)
        acc: dict[str, Any] = {
            "bufferView": len(self._buffer_views) - 1,
            "componentType": FLOAT if dtype == np.float32 else UINT32,
            "count": int(count),
            "type": _ACCESSOR_TYPE[ncomp],
        }
        if with_bounds:  # required for POSITION; exact float32 values, so no rounding
            acc["min"] = [float(v) for v in arr.min(axis=0)]
            acc["max"] = [float(v) for v in arr.max(axis=0)]
        self._accessors.append(acc)
        self._accessor_cache[key] = len(self._accessors) - 1
        return self._accessor_cache[key]

    def add_mesh(
        self,
        name: str,
        positions: np.ndarray,
        indices: np.ndarray,
        material: int,
        normals: np.ndarray | None = None,
        uvs: np.ndarray | None = None,
        tangents: np.ndarray | None = None,
    ) -> int:
        """One mesh with one triangle primitive. ``indices`` is (M, 3) or flat, < len(positions)."""
        n = len(positions)
        idx = np.asarray(indices).reshape(-1)
        if idx.size % 3 or (idx.size and (idx.min() < 0 or idx.max() >= n)):
            raise ValueError(f"{name}: indices must be triangles into {n} vertices")
        attrs = {"POSITION": self._accessor("POSITION", positions, np.float32, ARRAY_BUFFER, True)}
        for key, arr, ncomp in (("NORMAL", normals, 3), ("TANGENT", tangents, 4),
                                ("TEXCOORD_0", uvs, 2)):
            if arr is not None:
                if np.shape(arr) != (n, ncomp):
                    raise ValueError(f"{name}: {key} must be ({n}, {ncomp})")
                attrs[key] = self._accessor(key, arr, np.float32, ARRAY_BUFFER, False)
        prim = {
            "attributes": attrs,
            "indices": self._accessor("indices", idx, np.uint32, ELEMENT_ARRAY_BUFFER, False),
            "material": material,
            "mode": TRIANGLES,
        }
        self._meshes.append({"name": name, "primitives": [prim]})
        return len(self._meshes) - 1

    # -- textures and materials -----------------------------------------------------------------
    def add_texture(
        self, name: str, pixels: np.ndarray, wrap_s: int = REPEAT, wrap_t: int = REPEAT
    ) -> int:
        """An (H, W, 3|4) uint8 image, top row first, written as ``SCENE_name.png``."""
        px = np.ascontiguousarray(pixels, dtype=np.uint8)
        if px.ndim != 3 or px.shape[2] not in (3, 4):
            raise ValueError(f"{name}: texture must be (H, W, 3|4) uint8")
        self._images.append((name, px))
        sampler = {"magFilter": LINEAR, "minFilter": LINEAR, "wrapS": wrap_s, "wrapT": wrap_t}
        if sampler not in self._samplers:
            self._samplers.append(sampler)
        tex = {"sampler": self._samplers.index(sampler), "source": len(self._images) - 1}
        self._textures.append(tex)
        return len(self._textures) - 1

    def add_material(self, m: MaterialSpec) -> int:
        pbr: dict[str, Any] = {"baseColorFactor": _nums(m.base_color)}
        if m.base_color_texture is not None:
            pbr["baseColorTexture"] = {"index": m.base_color_texture}
        pbr["metallicFactor"] = _num(m.metallic)
        pbr["roughnessFactor"] = _num(m.roughness)
        if m.metallic_roughness_texture is not None:
            pbr["metallicRoughnessTexture"] = {"index": m.metallic_roughness_texture}
        mat: dict[str, Any] = {"name": m.name, "pbrMetallicRoughness": pbr}
        if m.normal_texture is not None:
            mat["normalTexture"] = {"index": m.normal_texture, "scale": _num(m.normal_scale)}
        if any(m.emissive):
            mat["emissiveFactor"] = _nums(m.emissive)
        if m.emissive_texture is not None:
            mat["emissiveTexture"] = {"index": m.emissive_texture}
        if m.alpha_mode not in ("OPAQUE", "MASK", "BLEND"):
            raise ValueError(f"{m.name}: bad alpha mode {m.alpha_mode}")
        if m.alpha_mode != "OPAQUE":
            mat["alphaMode"] = m.alpha_mode
        if m.alpha_mode == "MASK":
            mat["alphaCutoff"] = _num(m.alpha_cutoff)
        if m.double_sided:
            mat["doubleSided"] = True
        if m.emissive_strength != 1.0:
            self._extensions.add("KHR_materials_emissive_strength")
            mat["extensions"] = {
                "KHR_materials_emissive_strength": {"emissiveStrength": _num(m.emissive_strength)}
            }
        self._materials.append(mat)
        return len(self._materials) - 1

    # -- cameras, lights, nodes -----------------------------------------------------------------
    def add_camera(self, yfov: float, aspect_ratio: float, znear: float = 0.01) -> int:
        """Perspective camera with an infinite far plane; ``yfov`` in radians."""
        persp = {"aspectRatio": _num(aspect_ratio), "yfov": _num(yfov), "znear": _num(znear)}
        self._cameras.append({"type": "perspective", "perspective": persp})
        return len(self._cameras) - 1

    def add_directional_light(
        self, name: str, color: Sequence[float] = (1.0, 1.0, 1.0), intensity: float = 1.0
    ) -> int:
        """KHR_lights_punctual directional light; it shines along its node's -Z."""
        self._extensions.add("KHR_lights_punctual")
        light = {"name": name, "type": "directional", "color": _nums(color),
                 "intensity": _num(intensity)}
        self._lights.append(light)
        return len(self._lights) - 1

    def add_node(
        self,
        name: str,
        *,
        mesh: int | None = None,
        camera: int | None = None,
        light: int | None = None,
        translation: Sequence[float] | None = None,
        rotation: Sequence[float] | None = None,
        scale: Sequence[float] | None = None,
        matrix: Sequence[Sequence[float]] | None = None,
        parent: int | None = None,
    ) -> int:
        """A node with TRS (rotation as x, y, z, w) or a row-major 4x4 ``matrix``, not both."""
        if matrix is not None and (translation or rotation or scale):
            raise ValueError(f"{name}: a node has TRS or a matrix, not both")
        node: dict[str, Any] = {"name": name}
        for key, ref in (("mesh", mesh), ("camera", camera)):
            if ref is not None:
                node[key] = ref
        if matrix is not None:
            m = np.asarray(matrix, dtype=np.float64)
            node["matrix"] = _nums(m.T.reshape(-1))  # glTF stores matrices column-major
        for key, val in (("translation", translation), ("rotation", rotation), ("scale", scale)):
            if val is not None:
                node[key] = _nums(val)
        if light is not None:
            node["extensions"] = {"KHR_lights_punctual": {"light": light}}
        self._nodes.append(node)
        index = len(self._nodes) - 1
        if parent is not None:
            self._nodes[parent].setdefault("children", []).append(index)
        return index

    # -- output ---------------------------------------------------------------------------------
    def to_json(self, name: str) -> dict[str, Any]:
        children = {c for n in self._nodes for c in n.get("children", [])}
        doc: dict[str, Any] = {"asset": {"version": "2.0", "generator": self._generator}}
        if self._extensions:
            doc["extensionsUsed"] = sorted(self._extensions)
        doc["scene"] = 0
        doc["scenes"] = [{"nodes": [i for i in range(len(self._nodes)) if i not in children]}]
        doc["nodes"] = self._nodes
        for key, items in (("meshes", self._meshes), ("materials", self._materials),
                           ("textures", self._textures), ("samplers", self._samplers),
                           ("cameras", self._cameras)):
            if items:
                doc[key] = items
        if self._images:
            doc["images"] = [{"uri": f"{name}_{img}.png"} for img, _ in self._images]
        if self._bin:
            doc["accessors"] = self._accessors
            doc["bufferViews"] = self._buffer_views
            doc["buffers"] = [{"byteLength": len(self._bin), "uri": f"{name}.bin"}]
        if self._lights:
            doc["extensions"] = {"KHR_lights_punctual": {"lights": self._lights}}
        return doc

    def write(self, out_dir: Path, name: str) -> list[Path]:
        """Write ``name.gltf`` (+ ``name.bin`` and PNGs) into ``out_dir``; returns the paths."""
        out_dir.mkdir(parents=True, exist_ok=True)
        names = [img for img, _ in self._images]
        if len(set(names)) != len(names):
            raise ValueError(f"{name}: duplicate texture names")
        paths = [out_dir / f"{name}.gltf"]
        paths[0].write_text(json.dumps(self.to_json(name), indent=1) + "\n")
        if self._bin:
            paths.append(out_dir / f"{name}.bin")
            paths[-1].write_bytes(bytes(self._bin))
        for img, px in self._images:
            paths.append(out_dir / f"{name}_{img}.png")
            Image.fromarray(px).save(paths[-1], format="PNG", compress_level=9)
        return paths
