"""A small glTF 2.0 writer: meshes, metal-roughness materials, PNG textures, nodes, one camera kind
and KHR_lights_punctual directional lights. Writes ``NAME.gltf`` + ``NAME.bin`` + ``NAME_*.png``.

Output is deterministic: JSON keys keep insertion order, floats go through ``round`` so tiny libm
differences do not reach the file, and PNGs carry no timestamps.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

# glTF enums
BYTE, UBYTE, SHORT, USHORT, UINT32, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
_COMPONENT_TYPE = {np.dtype(np.int8): BYTE, np.dtype(np.uint8): UBYTE,
                   np.dtype(np.int16): SHORT, np.dtype(np.uint16): USHORT,
                   np.dtype(np.uint32): UINT32, np.dtype(np.float32): FLOAT}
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
    # written only for MASK (the spec ignores it otherwise); None leaves it to the default 0.5
    alpha_cutoff: float | None = 0.5
    double_sided: bool = False
    # extra textureInfo members by glTF key ("baseColorTexture", ...): texCoord, extensions
    texture_info: dict[str, dict[str, Any]] = field(default_factory=dict)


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
        self._scenes: list[list[int]] | None = None  # None: one scene of every root node
        self._scene = 0

    def set_scenes(self, scenes: list[list[int]], default: int) -> None:
        """Several glTF scenes (lists of root nodes) and the ``scene`` index to show."""
        self._scenes, self._scene = scenes, default

    def use_extension(self, name: str) -> None:
        self._extensions.add(name)

    # -- binary data ----------------------------------------------------------------------------
    def _accessor(self, role: str, data: np.ndarray, dtype: type, target: int | None,
                  with_bounds: bool, normalized: bool = False) -> int:
        arr = np.ascontiguousarray(data, dtype=dtype)
        if arr.ndim == 1:
            arr = arr[:, None]
        count, ncomp = arr.shape
        key = (role, arr.shape, arr.tobytes())
        if key in self._accessor_cache:  # same data, same semantic: share (one sphere, N materials)
            return self._accessor_cache[key]
        view = self._view(arr, target)
        acc: dict[str, Any] = {
            "bufferView": view,
            "componentType": _COMPONENT_TYPE[arr.dtype],
            "count": int(count),
            "type": _ACCESSOR_TYPE[ncomp],
        }
        if normalized:
            acc["normalized"] = True
        if with_bounds:  # required for POSITION; exact values, so no rounding
            acc["min"] = [float(v) for v in arr.min(axis=0)]
            acc["max"] = [float(v) for v in arr.max(axis=0)]
        self._accessors.append(acc)
        self._accessor_cache[key] = len(self._accessors) - 1
        return self._accessor_cache[key]

    def _view(self, arr: np.ndarray, target: int | None) -> int:
        """A 4-aligned buffer view of ``arr`` (count, ncomp); vertex elements whose size is not
        a multiple of 4 (u8 VEC3, u16 VEC3) are padded, with a byteStride, as glTF requires."""
        while len(self._bin) % 4:
            self._bin.append(0)
        elem = arr.dtype.itemsize * arr.shape[1]
        view: dict[str, Any] = {"buffer": 0, "byteOffset": len(self._bin)}
        if target == ARRAY_BUFFER and elem % 4:
            stride = elem + (-elem % 4)
            padded = np.zeros((arr.shape[0], stride), np.uint8)
            padded[:, :elem] = arr.view(np.uint8).reshape(arr.shape[0], elem)
            data = padded.tobytes()
            view["byteStride"] = stride
        else:
            data = arr.tobytes()
        view["byteLength"] = len(data)
        if target is not None:
            view["target"] = target
        self._bin += data
        self._buffer_views.append(view)
        return len(self._buffer_views) - 1

    def add_sparse(self, accessor: int, indices: Sequence[int], values: np.ndarray) -> None:
        """Give an accessor (not shared with another attribute) sparse substitutions."""
        acc = self._accessors[accessor]
        if acc["bufferView"] in {a.get("bufferView") for i, a in enumerate(self._accessors)
                                 if i != accessor}:
            raise ValueError("sparse substitution on a shared accessor")
        idx = np.asarray(indices, dtype=np.uint16)[:, None]
        vals = np.ascontiguousarray(values, dtype=np.float32).reshape(len(idx), -1)
        acc["sparse"] = {
            "count": len(idx),
            "indices": {"bufferView": self._view(idx, None), "componentType": USHORT},
            "values": {"bufferView": self._view(vals, None)},
        }
        if "min" in acc:  # bounds cover the substituted values too
            base = np.asarray(acc["min"]), np.asarray(acc["max"])
            acc["min"] = [float(v) for v in np.minimum(base[0], vals.min(axis=0))]
            acc["max"] = [float(v) for v in np.maximum(base[1], vals.max(axis=0))]
        for key in list(self._accessor_cache):  # never hand this accessor out again
            if self._accessor_cache[key] == accessor:
                del self._accessor_cache[key]

    def mesh_accessor(self, mesh: int, attribute: str) -> int:
        return self._meshes[mesh]["primitives"][0]["attributes"][attribute]

    def add_mesh(
        self,
        name: str,
        positions: np.ndarray,
        indices: np.ndarray,
        material: int,
        normals: np.ndarray | None = None,
        uvs: np.ndarray | None = None,
        tangents: np.ndarray | None = None,
        *,
        uvs1: np.ndarray | None = None,
        colors: np.ndarray | None = None,
        encodings: dict[str, tuple[type, bool]] | None = None,
    ) -> int:
        """One mesh with one triangle primitive. ``indices`` is (M, 3) or flat, < len(positions).

        ``colors`` (N, 3|4) is COLOR_0; ``encodings`` maps an attribute to (numpy dtype,
        normalized) for integer encodings: the data is then given already quantized."""
        n = len(positions)
        idx = np.asarray(indices).reshape(-1)
        if idx.size % 3 or (idx.size and (idx.min() < 0 or idx.max() >= n)):
            raise ValueError(f"{name}: indices must be triangles into {n} vertices")
        enc = encodings or {}
        pos_type, pos_norm = enc.get("POSITION", (np.float32, False))
        attrs = {"POSITION": self._accessor("POSITION", positions, pos_type, ARRAY_BUFFER, True,
                                            pos_norm)}
        color_comps = np.shape(colors)[1] if colors is not None else 4
        for key, arr, ncomp in (("NORMAL", normals, 3), ("TANGENT", tangents, 4),
                                ("TEXCOORD_0", uvs, 2), ("TEXCOORD_1", uvs1, 2),
                                ("COLOR_0", colors, color_comps)):
            if arr is not None:
                if np.shape(arr) != (n, ncomp):
                    raise ValueError(f"{name}: {key} must be ({n}, {ncomp})")
                dtype, norm = enc.get(key, (np.float32, False))
                attrs[key] = self._accessor(key, arr, dtype, ARRAY_BUFFER, False, norm)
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

    def _info(self, m: MaterialSpec, key: str, index: int, **extra: Any) -> dict[str, Any]:
        info = {"index": index, **extra, **m.texture_info.get(key, {})}
        self._extensions.update(info.get("extensions", {}))
        return info

    def add_material(self, m: MaterialSpec) -> int:
        pbr: dict[str, Any] = {"baseColorFactor": _nums(m.base_color)}
        if m.base_color_texture is not None:
            pbr["baseColorTexture"] = self._info(m, "baseColorTexture", m.base_color_texture)
        pbr["metallicFactor"] = _num(m.metallic)
        pbr["roughnessFactor"] = _num(m.roughness)
        if m.metallic_roughness_texture is not None:
            pbr["metallicRoughnessTexture"] = self._info(m, "metallicRoughnessTexture",
                                                         m.metallic_roughness_texture)
        mat: dict[str, Any] = {"name": m.name, "pbrMetallicRoughness": pbr}
        if m.normal_texture is not None:
            mat["normalTexture"] = self._info(m, "normalTexture", m.normal_texture,
                                              scale=_num(m.normal_scale))
        if any(m.emissive):
            mat["emissiveFactor"] = _nums(m.emissive)
        if m.emissive_texture is not None:
            mat["emissiveTexture"] = self._info(m, "emissiveTexture", m.emissive_texture)
        if m.alpha_mode not in ("OPAQUE", "MASK", "BLEND"):
            raise ValueError(f"{m.name}: bad alpha mode {m.alpha_mode}")
        if m.alpha_mode != "OPAQUE":
            mat["alphaMode"] = m.alpha_mode
        if m.alpha_mode == "MASK" and m.alpha_cutoff is not None:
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
        doc["scene"] = self._scene
        roots = [i for i in range(len(self._nodes)) if i not in children]
        doc["scenes"] = [{"nodes": nodes} for nodes in (self._scenes or [roots])]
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
