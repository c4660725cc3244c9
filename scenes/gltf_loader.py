"""glTF 2.0 reader (.gltf with external or data: buffers, and .glb) into the scene model.

Our own reader (json + numpy) so that every malformed input becomes an ``InputError`` naming
the file and the problem, and so that exactly the supported subset is accepted: triangle
primitives, metal-roughness materials, perspective cameras and directional lights.
"""

from __future__ import annotations

import json
import math
import struct
import warnings
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, UnidentifiedImageError

from scenes.errors import InputError
from scenes.gltf_features import extension_effect
from scenes.gltf_uri import decode_data_uri, is_data_uri, resolve_file_uri
from scenes.model import (
    IDENTITY_UV,
    AlphaMode,
    Camera,
    DirectionalLight,
    Instance,
    Material,
    Mesh,
    Scene,
    Texture,
    TextureRef,
)
from scenes.tangents import uv_tangents

SUPPORTED_EXTENSIONS = frozenset({
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
})
MAX_TEXTURE_SIDE = 16384
# 64 M texels (8192 x 8192, 256 MiB as RGBA8): a few kilobytes of PNG can claim 16384 x 16384,
# which would decode to 1 GiB; refused from the header before decoding.
MAX_TEXTURE_PIXELS = 1 << 26
MAX_TRIANGLES = 50_000_000  # instanced, over the whole scene
MAX_JSON_BYTES = 64 << 20  # a .gltf file or a GLB's JSON chunk; data: URIs included
# An accessor without a bufferView is all zeros: memory the file does not pay for, so bounded.
MAX_ZERO_ACCESSOR_BYTES = 64 << 20
# glTF's rotations are unit quaternions; exporters round them, a broken one is far off.
ROTATION_UNIT_TOLERANCE = 1e-3

_GLB_MAGIC = 0x46546C67  # "glTF"
_CHUNK_JSON = 0x4E4F534A
_CHUNK_BIN = 0x004E4942

_COMPONENT_DTYPES = {
    5120: np.dtype("<i1"),
    5121: np.dtype("<u1"),
    5122: np.dtype("<i2"),
    5123: np.dtype("<u2"),
    5125: np.dtype("<u4"),
    5126: np.dtype("<f4"),
}
# Normalized integers map to [0, 1] (unsigned) or [-1, 1] (signed, max(c / MAX, -1)).
_NORMALIZE_DIVISOR = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0, 5125: 4294967295.0}
_TYPE_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
_COMPONENT_NAMES = {
    5120: "byte",
    5121: "unsigned byte",
    5122: "short",
    5123: "unsigned short",
    5125: "unsigned int",
    5126: "float",
}
# The (componentType, normalized) pairs each attribute may use: glTF 2.0 core, and what
# KHR_mesh_quantization adds. Integer texture coordinates and colours must be normalized in core.
_F, _UN = (5126, False), ((5121, True), (5123, True))
_ATTRIBUTE_COMPONENTS: dict[str, frozenset[tuple[int, bool]]] = {
    "POSITION": frozenset({_F}),
    "NORMAL": frozenset({_F}),
    "TANGENT": frozenset({_F}),
    "TEXCOORD_0": frozenset({_F, *_UN}),
    "TEXCOORD_1": frozenset({_F, *_UN}),
    "COLOR_0": frozenset({_F, *_UN}),
}
_QUANTIZED_EXTRA: dict[str, frozenset[tuple[int, bool]]] = {
    "POSITION": frozenset((c, n) for c in (5120, 5121, 5122, 5123) for n in (False, True)),
    "NORMAL": frozenset({(5120, True), (5122, True)}),
    "TANGENT": frozenset({(5120, True), (5122, True)}),
    "TEXCOORD_0": frozenset({(5120, False), (5120, True), (5121, False), (5122, False),
                             (5122, True), (5123, False)}),
}
_QUANTIZED_EXTRA["TEXCOORD_1"] = _QUANTIZED_EXTRA["TEXCOORD_0"]
_WRAP_MODES = {10497, 33071, 33648}
_ALPHA_MODES = {"OPAQUE": AlphaMode.OPAQUE, "MASK": AlphaMode.MASK, "BLEND": AlphaMode.BLEND}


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


@dataclass
class _Loader:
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

    # ---- document ---------------------------------------------------------------------------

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

    def _error(self, problem: str) -> InputError:
        return InputError(self.path, problem)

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

    def _warn(self, message: str) -> None:
        if self.strict:
            raise self._error(f"{message} (strict mode)")
        warnings.warn(f"{self.path}: {message}", stacklevel=4)

    def _record(self, file: Path) -> None:
        if file not in self.scene.files:
            self.scene.files.append(file)

    def _read_document(self) -> dict[str, Any]:
        is_glb = self.path.suffix.lower() == ".glb"
        size = self.path.stat().st_size
        if not is_glb and size > MAX_JSON_BYTES:
            raise self._error(f"{size}-byte glTF JSON exceeds the limit of {MAX_JSON_BYTES} bytes")
        data = self.path.read_bytes()
        if is_glb or data[:4] == b"glTF":
            json_bytes = self._split_glb(data)
        else:
            json_bytes = data
        if len(json_bytes) > MAX_JSON_BYTES:
            raise self._error(
                f"{len(json_bytes)}-byte JSON chunk exceeds the limit of {MAX_JSON_BYTES} bytes"
            )
        try:
            doc = json.loads(json_bytes.decode("utf-8-sig"))
        except UnicodeDecodeError as exc:
            raise self._error(f"malformed JSON: not UTF-8 ({exc})") from exc
        except json.JSONDecodeError as exc:
            raise self._error(
                f"malformed JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
            ) from exc
        except RecursionError as exc:
            raise self._error("malformed JSON: nested too deeply") from exc
        if not isinstance(doc, dict):
            raise self._error("malformed glTF: the top level is not a JSON object")
        return doc

    def _split_glb(self, data: bytes) -> bytes:
        if len(data) < 20:
            raise self._error("truncated GLB: shorter than its 12-byte header and one chunk")
        magic, version, length = struct.unpack_from("<III", data, 0)
        if magic != _GLB_MAGIC:
            raise self._error("not a GLB file (bad magic)")
        if version != 2:
            raise self._error(f"GLB container version {version} unsupported (need 2)")
        if length > len(data):
            raise self._error(f"truncated GLB: header says {length} bytes, file has {len(data)}")
        json_chunk: bytes | None = None
        offset = 12
        index = 0
        while offset + 8 <= length:
            chunk_len, chunk_type = struct.unpack_from("<II", data, offset)
            start, end = offset + 8, offset + 8 + chunk_len
            if end > length:
                raise self._error(f"truncated GLB: chunk {index} runs past the end of the file")
            if index == 0:
                if chunk_type != _CHUNK_JSON:
                    raise self._error("malformed GLB: the first chunk is not JSON")
                json_chunk = data[start:end]
            elif index == 1 and chunk_type == _CHUNK_BIN:
                self.glb_bin = data[start:end]
            offset = end + (-chunk_len % 4)  # chunks are 4-byte aligned
            index += 1
        if json_chunk is None:
            raise self._error("malformed GLB: no JSON chunk")
        return json_chunk.rstrip(b" \x00")

    def _check_asset(self) -> None:
        asset = self.doc.get("asset")
        if not isinstance(asset, dict) or "version" not in asset:
            raise self._error("malformed glTF: missing asset.version")
        version = str(asset["version"])
        if not version.startswith("2."):
            raise self._error(f"glTF version {version} unsupported (need 2.x)")

    def _check_extensions(self) -> None:
        required = list(self.doc.get("extensionsRequired", []))
        bad = sorted(set(required) - SUPPORTED_EXTENSIONS)
        if bad:
            raise self._error(f"required extension(s) unsupported: {', '.join(bad)}")
        used = sorted(set(self.doc.get("extensionsUsed", [])) - SUPPORTED_EXTENSIONS)
        if used:
            effects = "; ".join(f"{e}: {extension_effect(e)}" for e in used)
            self._warn(f"ignoring unsupported extension(s) {', '.join(used)} (the image has "
                       f"{effects})")
        if self.doc.get("animations"):
            self._warn(f"{len(self.doc['animations'])} animation(s) ignored: the scene is drawn "
                       "in its rest pose")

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

    # ---- node hierarchy ---------------------------------------------------------------------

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

    def _vector(self, value: Any, n: int, what: str) -> np.ndarray:
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape != (n,) or not np.all(np.isfinite(arr)):
            raise self._error(f"{what} must be {n} finite numbers, got {value!r}")
        return arr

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

    # ---- cameras and lights -----------------------------------------------------------------

    def _choose_camera(self) -> None:
        """Only the chosen camera is read: a broken camera the render does not use is no error."""
        choice = self.camera_choice
        if choice == "auto" or (not self._camera_nodes and choice is None):
            return
        nodes = self.doc["nodes"]
        if choice is None:
            chosen = self._camera_nodes[0]
        elif choice.isdigit():
            cam = int(choice)
            count = len(self.doc.get("cameras", []))
            if cam >= count:
                raise self._error(f"--camera {cam}: out of range ({count} cameras)")
            matches = [c for c in self._camera_nodes if nodes[c[0]]["camera"] == cam]
            if not matches:
                raise self._error(f"--camera {cam}: no node of the scene carries camera {cam}")
            chosen = matches[0]
        else:
            cameras = self.doc.get("cameras", [])

            def name_of(c: tuple[int, np.ndarray]) -> list[Any]:
                cam = nodes[c[0]]["camera"]
                own = cameras[cam].get("name") if isinstance(cam, int) and 0 <= cam < len(
                    cameras) and isinstance(cameras[cam], dict) else None
                return [own, nodes[c[0]].get("name")]

            matches = [c for c in self._camera_nodes if choice in name_of(c)]
            if not matches:
                known = sorted({str(n) for c in self._camera_nodes for n in name_of(c) if n})
                raise self._error(f"--camera {choice!r}: no camera or camera node of that name "
                                  f"(named: {', '.join(known) or 'none'})")
            chosen = matches[0]
        index, to_world = chosen
        self.scene.camera = self._camera(nodes[index]["camera"], index, to_world)

    def _camera(self, cam_index: Any, node_index: int, to_world: np.ndarray) -> Camera:
        cam = self._item("cameras", cam_index, f"node {node_index}")
        label = f"camera {cam_index} ({cam.get('name', 'unnamed')}) on node {node_index}"
        if cam.get("type") != "perspective":
            kind = cam.get("type")
            raise self._error(f"{label}: {kind!r} cameras unsupported (perspective only)")
        persp = cam.get("perspective", {})
        yfov = float(persp.get("yfov", float("nan")))
        znear = float(persp.get("znear", float("nan")))
        if not 0.0 < yfov < math.pi:
            raise self._error(f"{label}: yfov {yfov} must be in (0, pi) radians")
        if not znear > 0.0 or not math.isfinite(znear):
            raise self._error(f"{label}: znear {znear} must be positive")
        if "zfar" in persp and not float(persp["zfar"]) > znear:
            raise self._error(f"{label}: zfar {persp['zfar']} must be greater than znear {znear}")
        # Cameras ignore the node's scale (glTF spec); keep only the rotation and translation.
        linear = to_world[:3, :3]
        u, sigma, vt = np.linalg.svd(linear)
        if sigma[-1] < 1e-12 * max(sigma[0], 1e-300):
            raise self._error(f"{label}: degenerate (zero-scale) camera transform")
        rotation = u @ vt
        if np.linalg.det(rotation) < 0.0:
            raise self._error(f"{label}: camera transform mirrors the image (negative scale)")
        matrix = np.eye(4)
        matrix[:3, :3] = rotation
        matrix[:3, 3] = to_world[:3, 3]
        return Camera(to_world=matrix, yfov=yfov, znear=znear)

    def _light(self, light_index: Any, node_index: int, to_world: np.ndarray) -> None:
        lights = self.doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
        if not isinstance(light_index, int) or not 0 <= light_index < len(lights):
            raise self._error(
                f"node {node_index} refers to KHR_lights_punctual light {light_index}, "
                f"out of range ({len(lights)} lights)"
            )
        light = lights[light_index]
        kind = light.get("type")
        label = f"light {light_index} ({light.get('name', 'unnamed')}, {kind})"
        if kind != "directional":
            self._warn(f"{label} on node {node_index} ignored: only directional lights supported")
            return
        color = self._vector(light.get("color", [1, 1, 1]), 3, f"{label} color")
        intensity = float(light.get("intensity", 1.0))
        if not math.isfinite(intensity) or intensity < 0.0 or np.any(color < 0.0):
            raise self._error(f"{label}: colour and intensity must be finite and non-negative")
        direction = to_world[:3, :3] @ np.array([0.0, 0.0, -1.0])
        norm = float(np.linalg.norm(direction))
        if not norm > 1e-12:
            raise self._error(f"{label} on node {node_index}: degenerate transform")
        irradiance = tuple(float(c) * intensity for c in color)
        self.scene.lights.append(
            DirectionalLight(direction=direction / norm, irradiance=irradiance)
        )

    # ---- meshes -----------------------------------------------------------------------------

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

    def _accessor(
        self,
        index: Any,
        what: str,
        ncomp: int | tuple[int, ...],
        attribute: str | None = None,
        index_buffer: bool = False,
    ) -> np.ndarray:
        """Decode accessor ``index`` to (count, ncomp) float32, or uint32 for an index buffer.

        Sizes are checked against the header (count, offsets, stride, the buffer's length) before
        anything is allocated, so an absurd count costs nothing.
        """
        acc = self._item("accessors", index, what)
        where = f"{what} (accessor {index})"
        ctype = acc.get("componentType")
        if ctype not in _COMPONENT_DTYPES:
            raise self._error(f"{where}: unknown componentType {ctype}")
        comps = _TYPE_COMPONENTS.get(acc.get("type"))
        wanted = (ncomp,) if isinstance(ncomp, int) else ncomp
        if comps not in wanted:
            expected = " or ".join(str(n) for n in wanted)
            raise self._error(
                f"{where}: type {acc.get('type')!r}, expected {expected} component(s)")
        count = acc.get("count")
        if not isinstance(count, int) or count < 0:
            raise self._error(f"{where}: bad count {count!r}")
        if count > 3 * MAX_TRIANGLES:
            raise self._error(f"{where}: absurd count {count} (limit {3 * MAX_TRIANGLES})")
        dtype = _COMPONENT_DTYPES[ctype]
        if index_buffer and ctype not in (5121, 5123, 5125):
            raise self._error(f"{where}: indices must be unsigned byte, short or int")
        self._check_attribute_components(acc, ctype, attribute, where)
        elem = dtype.itemsize * comps

        if "bufferView" not in acc:
            if count * elem > MAX_ZERO_ACCESSOR_BYTES:
                raise self._error(
                    f"{where}: {count} elements without a bufferView (all zeros) would take "
                    f"{count * elem} bytes, limit {MAX_ZERO_ACCESSOR_BYTES}"
                )
            raw = np.zeros((count, comps), dtype=dtype)  # spec: no bufferView means zeros
        else:
            raw = self._view_array(acc["bufferView"], acc.get("byteOffset", 0), count, comps,
                                   dtype, where)
        if "sparse" in acc:
            self._apply_sparse(raw, acc["sparse"], dtype, where)
        if index_buffer:
            return raw.astype(np.uint32)
        if acc.get("normalized", False) and ctype in _NORMALIZE_DIVISOR:
            values = raw.astype(np.float64) / _NORMALIZE_DIVISOR[ctype]
            return np.maximum(values, -1.0).astype(np.float32)
        return raw.astype(np.float32)

    def _view_array(self, view_index: Any, byte_offset: Any, count: int, comps: int,
                    dtype: np.dtype, where: str, strided: bool = True) -> np.ndarray:
        """``count`` elements of ``comps`` components from a buffer view, bounds checked first.
        Sparse indices and values are tightly packed (``strided`` False ignores byteStride)."""
        elem = dtype.itemsize * comps
        view = self._item("bufferViews", view_index, where)
        data = self._buffer(view.get("buffer"), f"bufferView {view_index}")
        view_offset = int(view.get("byteOffset", 0))
        view_length = int(view.get("byteLength", -1))
        if view_offset < 0 or view_length < 0 or view_offset + view_length > len(data):
            raise self._error(
                f"bufferView {view_index}: bytes [{view_offset}, {view_offset + view_length})"
                f" out of range of buffer {view.get('buffer')} ({len(data)} bytes)"
            )
        if "byteStride" in view:
            declared = view["byteStride"]
            valid = isinstance(declared, int) and 4 <= declared <= 252 and declared % 4 == 0
            if not valid:
                raise self._error(
                    f"bufferView {view_index}: byteStride {declared!r} must be a multiple "
                    "of 4 in [4, 252]"
                )
        stride = (int(view.get("byteStride", 0)) if strided else 0) or elem
        if stride < elem:
            raise self._error(
                f"bufferView {view_index}: byteStride {stride} < element size {elem} of "
                f"{where}: consecutive elements would overlap"
            )
        offset = int(byte_offset)
        needed = offset + stride * (count - 1) + elem if count else 0
        if offset < 0 or needed > view_length:
            raise self._error(
                f"{where}: {count} elements need {needed} bytes, bufferView {view_index} "
                f"has {view_length}"
            )
        if offset % dtype.itemsize or (view_offset + offset) % dtype.itemsize:
            raise self._error(f"{where}: byteOffset {offset} is not a multiple of the "
                              f"component size {dtype.itemsize}")
        return np.ndarray(
            shape=(count, comps),
            dtype=dtype,
            buffer=data,
            offset=view_offset + offset,
            strides=(stride, dtype.itemsize),
        ).copy()

    def _apply_sparse(self, raw: np.ndarray, sparse: Any, dtype: np.dtype, where: str) -> None:
        """Substitute the sparse values into ``raw`` (the base: a view's data or zeros)."""
        where = f"{where} sparse"
        if not isinstance(sparse, dict):
            raise self._error(f"{where}: must be an object")
        n = sparse.get("count")
        if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= len(raw):
            raise self._error(f"{where}: count {n!r} must be in [1, {len(raw)}]")
        idx, vals = sparse.get("indices"), sparse.get("values")
        if not isinstance(idx, dict) or not isinstance(vals, dict):
            raise self._error(f"{where}: needs indices and values objects")
        ictype = idx.get("componentType")
        if ictype not in (5121, 5123, 5125):
            raise self._error(f"{where}: indices componentType {ictype!r} must be unsigned byte, "
                              "short or int")
        indices = self._view_array(idx.get("bufferView"), idx.get("byteOffset", 0), n, 1,
                                   _COMPONENT_DTYPES[ictype], f"{where} indices",
                                   strided=False)[:, 0].astype(np.int64)
        if np.any(np.diff(indices) <= 0):
            raise self._error(f"{where}: indices are not strictly increasing")
        if indices[-1] >= len(raw):
            raise self._error(f"{where}: index {int(indices[-1])} out of range "
                              f"({len(raw)} elements)")
        raw[indices] = self._view_array(vals.get("bufferView"), vals.get("byteOffset", 0), n,
                                        raw.shape[1], dtype, f"{where} values", strided=False)

    def _check_attribute_components(
        self, acc: dict[str, Any], ctype: int, attribute: str | None, where: str
    ) -> None:
        allowed = _ATTRIBUTE_COMPONENTS.get(attribute or "")
        if allowed is None:
            return
        if "KHR_mesh_quantization" in self.doc.get("extensionsUsed", []):
            allowed = allowed | _QUANTIZED_EXTRA.get(attribute or "", frozenset())
        normalized = bool(acc.get("normalized", False)) and ctype != 5126
        if ctype not in {c for c, _ in allowed}:
            names = ", ".join(_COMPONENT_NAMES[c] for c in sorted({c for c, _ in allowed}))
            raise self._error(
                f"{where}: componentType {ctype} ({_COMPONENT_NAMES[ctype]}) not allowed for "
                f"{attribute} (allowed: {names})"
            )
        if (ctype, normalized) not in allowed:
            state = "normalized" if not normalized else "not normalized"
            raise self._error(f"{where}: integer {attribute} must be {state}")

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

    # ---- materials and textures -------------------------------------------------------------

    def _material(self, index: Any, referrer: str) -> int:
        if index in self._materials:
            return self._materials[index]
        if index is None:
            material = Material()  # glTF default material: base 1, metallic 1, roughness 1
        else:
            material = self._load_material(index, referrer)
        self._materials[index] = len(self.scene.materials)
        self.scene.materials.append(material)
        return self._materials[index]

    def _load_material(self, index: int, referrer: str) -> Material:
        mat = self._item("materials", index, referrer)
        label = f"material {index} ({mat.get('name', 'unnamed')})"
        pbr = mat.get("pbrMetallicRoughness", {})
        base = self._factor(pbr.get("baseColorFactor", [1, 1, 1, 1]), 4, f"{label} baseColorFactor")
        metallic = self._factor([pbr.get("metallicFactor", 1.0)], 1, f"{label} metallicFactor")
        roughness = self._factor([pbr.get("roughnessFactor", 1.0)], 1, f"{label} roughnessFactor")
        emissive = self._factor(mat.get("emissiveFactor", [0, 0, 0]), 3, f"{label} emissiveFactor")
        strength_ext = mat.get("extensions", {}).get("KHR_materials_emissive_strength", {})
        strength = float(strength_ext.get("emissiveStrength", 1.0))
        if not math.isfinite(strength) or strength < 0.0:
            raise self._error(f"{label}: emissiveStrength {strength} must be finite and >= 0")
        alpha_name = mat.get("alphaMode", "OPAQUE")
        if alpha_name not in _ALPHA_MODES:
            raise self._error(f"{label}: unknown alphaMode {alpha_name!r}")
        cutoff = float(mat.get("alphaCutoff", 0.5))
        if not math.isfinite(cutoff) or cutoff < 0.0:
            raise self._error(f"{label}: alphaCutoff {cutoff} must be >= 0")
        if "occlusionTexture" in mat:
            # by design, not a loss: the path tracer computes occlusion itself (no --strict error)
            warnings.warn(f"{self.path}: {label}: occlusionTexture not applied (ambient occlusion "
                          "is what path tracing computes)", stacklevel=4)
        normal_info = mat.get("normalTexture")
        normal_scale = float(normal_info.get("scale", 1.0)) if normal_info else 1.0
        if not math.isfinite(normal_scale):
            raise self._error(f"{label}: non-finite normalTexture scale")
        return Material(
            name=mat.get("name") or f"material{index}",
            base_color=tuple(base),
            base_color_texture=self._texture_ref(pbr.get("baseColorTexture"), True, label),
            metallic=metallic[0],
            roughness=roughness[0],
            metallic_roughness_texture=self._texture_ref(
                pbr.get("metallicRoughnessTexture"), False, label
            ),
            normal_texture=self._texture_ref(normal_info, False, label),
            normal_scale=normal_scale,
            emissive=tuple(e * strength for e in emissive),
            emissive_texture=self._texture_ref(mat.get("emissiveTexture"), True, label),
            alpha_mode=_ALPHA_MODES[alpha_name],
            alpha_cutoff=cutoff,
            double_sided=bool(mat.get("doubleSided", False)),
        )

    def _factor(self, value: Any, n: int, what: str) -> list[float]:
        arr = self._vector(value, n, what)
        # The schema bounds factors to [0, 1]; tolerate exporter round-off, reject the rest.
        if np.any(arr < -1e-6) or np.any(arr > 1.0 + 1e-6):
            raise self._error(f"{what} {value!r} outside [0, 1]")
        return [float(x) for x in np.clip(arr, 0.0, 1.0)]

    def _texture_ref(self, info: Any, srgb: bool, label: str) -> TextureRef | None:
        if info is None:
            return None
        if not isinstance(info, dict):
            raise self._error(f"{label}: a textureInfo must be an object")
        texcoord = info.get("texCoord", 0)
        transform = IDENTITY_UV
        ext = info.get("extensions", {}).get("KHR_texture_transform")
        if ext is not None:
            transform = self._uv_transform(ext, label)
            texcoord = ext.get("texCoord", texcoord)
        if texcoord not in (0, 1) or isinstance(texcoord, bool):
            raise self._error(f"{label}: texCoord {texcoord} unsupported (TEXCOORD_0 and "
                              "TEXCOORD_1 only)")
        index = info.get("index")
        key = (index, srgb)
        if key not in self._textures:
            texture = self._load_texture(index, srgb, label)
            self._textures[key] = len(self.scene.textures)
            self.scene.textures.append(texture)
        return TextureRef(index=self._textures[key], texcoord=texcoord, transform=transform)

    def _uv_transform(self, ext: Any, label: str) -> tuple[float, ...]:
        """KHR_texture_transform: T(offset) R(rotation) S(scale) as a 2x3 row-major matrix."""
        if not isinstance(ext, dict):
            raise self._error(f"{label}: KHR_texture_transform must be an object")
        what = f"{label} KHR_texture_transform"
        ox, oy = self._vector(ext.get("offset", [0, 0]), 2, f"{what} offset")
        sx, sy = self._vector(ext.get("scale", [1, 1]), 2, f"{what} scale")
        (r,) = self._vector([ext.get("rotation", 0.0)], 1, f"{what} rotation")
        c, s = math.cos(r), math.sin(r)
        # The extension's GLSL literally: rotation = mat3(c, s, 0, -s, c, 0, 0, 0, 1) is
        # column-major, i.e. rows (c, -s) and (s, c); then T R S applied to (u, v, 1).
        return (c * sx, -s * sy, float(ox), s * sx, c * sy, float(oy))

    def _load_texture(self, index: Any, srgb: bool, label: str) -> Texture:
        tex = self._item("textures", index, label)
        if "source" not in tex:
            raise self._error(f"texture {index}: no source image (or only an extension's)")
        image_index = tex["source"]
        image = self._item("images", image_index, f"texture {index}")
        what = f"image {image_index}"
        if "uri" in image:
            data, source = self._read_uri(image["uri"], what)
        elif "bufferView" in image:
            view_index = image["bufferView"]
            view = self._item("bufferViews", view_index, what)
            buf = self._buffer(view.get("buffer"), f"bufferView {view_index}")
            start = int(view.get("byteOffset", 0))
            end = start + int(view.get("byteLength", 0))
            if start < 0 or end > len(buf):
                raise self._error(f"{what}: bufferView {view_index} out of range of its buffer")
            data = buf[start:end]
            source = self.path
        else:
            raise self._error(f"{what}: neither uri nor bufferView")
        wrap_s = wrap_t = 10497
        if "sampler" in tex:
            sampler = self._item("samplers", tex["sampler"], f"texture {index}")
            if sampler.get("magFilter") == 9728:
                self._warn(f"sampler {tex['sampler']}: magFilter NEAREST ignored; textures are "
                           "filtered bilinearly (magnified texels look smooth, not blocky)")
            wrap_s = sampler.get("wrapS", 10497)
            wrap_t = sampler.get("wrapT", 10497)
            if wrap_s not in _WRAP_MODES or wrap_t not in _WRAP_MODES:
                raise self._error(f"sampler {tex['sampler']}: unknown wrap mode {wrap_s}/{wrap_t}")
        name = tex.get("name") or image.get("name") or image.get("uri", f"texture{index}")
        if str(name).startswith("data:"):
            name = f"texture{index}"
        return Texture(
            name=str(name),
            pixels=_decode_image(data, source, what),
            srgb=srgb,
            source=source,
            wrap_s=wrap_s,
            wrap_t=wrap_t,
        )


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


def _decode_image(data: bytes, source: Path, what: str) -> np.ndarray:
    """PNG/JPEG bytes -> (H, W, 4) uint8, top row first (pillow's order, glTF's too).

    The size comes from the header (pillow opens lazily) and is checked before decoding.
    """
    png_size = _png_header_size(data)
    if png_size is not None:  # before pillow, which refuses some sizes with vaguer messages
        _check_texture_size(*png_size, source, what)
    try:
        with warnings.catch_warnings():
            # Our own limit is below pillow's; its warning would be a second line on stderr.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            img = Image.open(BytesIO(data))
        with img:
            width, height = img.size
            _check_texture_size(width, height, source, what)
            if img.format not in ("PNG", "JPEG"):
                raise InputError(source, f"{what}: image format {img.format} unsupported")
            if img.mode.startswith("I;16") or img.mode == "I":
                # 16-bit greyscale PNG: pillow's convert() would clip, so rescale ourselves.
                grey = (np.asarray(img, dtype=np.uint32) >> 8).astype(np.uint8)
                rgba = np.empty((*grey.shape, 4), dtype=np.uint8)
                rgba[..., :3] = grey[..., None]
                rgba[..., 3] = 255
                return rgba
            return np.ascontiguousarray(np.asarray(img.convert("RGBA"), dtype=np.uint8))
    except InputError:
        raise
    except Image.DecompressionBombError as exc:  # pillow's own limit, from the header too
        raise InputError(
            source, f"{what}: texture has more than {MAX_TEXTURE_PIXELS} texels ({exc})"
        ) from exc
    except UnidentifiedImageError as exc:  # its message names a BytesIO, not the file
        raise InputError(source, f"{what}: cannot decode image (not a PNG or JPEG)") from exc
    except (OSError, ValueError) as exc:
        raise InputError(source, f"{what}: cannot decode image ({exc})") from exc


def _png_header_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) from a PNG's IHDR chunk (always first, at a fixed offset), else None."""
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR" or len(data) < 24:
        return None
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def _check_texture_size(width: int, height: int, source: Path, what: str) -> None:
    if width < 1 or height < 1:
        raise InputError(source, f"{what}: {width}x{height} texture is empty")
    if width > MAX_TEXTURE_SIDE or height > MAX_TEXTURE_SIDE:
        raise InputError(
            source,
            f"{what}: {width}x{height} texture exceeds {MAX_TEXTURE_SIDE}x{MAX_TEXTURE_SIDE}",
        )
    if width * height > MAX_TEXTURE_PIXELS:
        raise InputError(
            source, f"{what}: {width}x{height} texture has more than {MAX_TEXTURE_PIXELS} texels"
        )


def _quat_to_matrix(q: np.ndarray, loader: _Loader, node: int) -> np.ndarray:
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
