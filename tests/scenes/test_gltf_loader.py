"""glTF loader: small files built here, valid and broken."""

from __future__ import annotations

import base64
import json
import math
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from scenes import SceneNotice, load_scene
from scenes.errors import InputError
from scenes.gltf_loader import load_gltf
from scenes.model import AlphaMode

_CTYPE = {
    np.dtype("float32"): 5126,
    np.dtype("uint16"): 5123,
    np.dtype("uint32"): 5125,
    np.dtype("uint8"): 5121,
}
_TYPE = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}

TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)


class Builder:
    """Accumulates one binary buffer and a glTF document referring to it."""

    def __init__(self) -> None:
        self.bin = bytearray()
        self.doc: dict[str, Any] = {
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": []}],
            "nodes": [],
            "meshes": [],
            "accessors": [],
            "bufferViews": [],
        }

    def accessor(self, array: np.ndarray, normalized: bool = False) -> int:
        array = np.ascontiguousarray(array)
        comps = 1 if array.ndim == 1 else array.shape[1]
        self.bin += b"\0" * (-len(self.bin) % 4)
        self.doc["bufferViews"].append(
            {"buffer": 0, "byteOffset": len(self.bin), "byteLength": array.nbytes}
        )
        self.bin += array.tobytes()
        acc: dict[str, Any] = {
            "bufferView": len(self.doc["bufferViews"]) - 1,
            "componentType": _CTYPE[array.dtype],
            "count": len(array),
            "type": _TYPE[comps],
        }
        if normalized:
            acc["normalized"] = True
        if array.dtype == np.float32 and comps == 3:
            acc["min"] = array.min(axis=0).tolist()
            acc["max"] = array.max(axis=0).tolist()
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def mesh(self, positions: np.ndarray, indices: np.ndarray | None = None, **attrs: Any) -> int:
        prim: dict[str, Any] = {"attributes": {"POSITION": self.accessor(positions)}}
        for name, value in attrs.items():
            if name == "material":
                prim["material"] = value
            else:
                prim["attributes"][name] = self.accessor(value)
        if indices is not None:
            prim["indices"] = self.accessor(indices)
        self.doc["meshes"].append({"name": f"m{len(self.doc['meshes'])}", "primitives": [prim]})
        return len(self.doc["meshes"]) - 1

    def node(self, root: bool = True, **fields: Any) -> int:
        self.doc["nodes"].append(fields)
        index = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(index)
        return index

    def write_gltf(self, path: Path, buffer: str = "datauri") -> Path:
        doc = json.loads(json.dumps(self.doc))
        if buffer == "datauri":
            uri = "data:application/octet-stream;base64," + base64.b64encode(self.bin).decode()
        else:
            uri = buffer
            (path.parent / buffer).write_bytes(bytes(self.bin))
        doc["buffers"] = [{"byteLength": len(self.bin), "uri": uri}]
        path.write_text(json.dumps(doc))
        return path

    def write_glb(self, path: Path) -> Path:
        doc = json.loads(json.dumps(self.doc))
        doc["buffers"] = [{"byteLength": len(self.bin)}]
        js = json.dumps(doc).encode()
        js += b" " * (-len(js) % 4)
        bn = bytes(self.bin) + b"\0" * (-len(self.bin) % 4)
        body = struct.pack("<II", len(js), 0x4E4F534A) + js
        body += struct.pack("<II", len(bn), 0x004E4942) + bn
        path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
        return path


def perspective(yfov: float = 0.8) -> dict[str, Any]:
    return {"type": "perspective", "perspective": {"yfov": yfov, "znear": 0.05}}


def quat_axis_angle(axis: tuple[float, float, float], angle: float) -> list[float]:
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return [*(a * math.sin(angle / 2)).tolist(), math.cos(angle / 2)]


def assert_input_error(exc: pytest.ExceptionInfo[InputError], file: Path, *words: str) -> None:
    err = exc.value
    assert err.path is not None and err.path.resolve() == file.resolve(), str(err)
    for word in words:
        assert word.lower() in err.problem.lower(), str(err)


# ---- valid inputs ------------------------------------------------------------------------------


def test_triangle_with_data_uri_buffer(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE, np.array([0, 1, 2], dtype=np.uint16)))
    path = b.write_gltf(tmp_path / "tri.gltf")
    scene = load_gltf(path)

    assert scene.source == path and scene.files == [path]
    assert len(scene.meshes) == 1 and len(scene.instances) == 1
    mesh = scene.meshes[0]
    np.testing.assert_array_equal(mesh.positions, TRIANGLE)
    assert mesh.indices.dtype == np.uint32 and mesh.indices.tolist() == [[0, 1, 2]]
    # No NORMAL: computed from the CCW winding, +Z here.
    np.testing.assert_allclose(mesh.normals, np.tile([0, 0, 1], (3, 1)), atol=1e-6)
    assert mesh.texcoords is None and mesh.tangents is None
    # No material: the glTF default (white, metallic 1, roughness 1).
    mat = scene.materials[mesh.material]
    assert mat.base_color == (1.0, 1.0, 1.0, 1.0) and mat.metallic == 1.0 and mat.roughness == 1.0
    np.testing.assert_array_equal(scene.instances[0].to_world, np.eye(4))
    assert scene.camera is None and scene.lights == []


def test_glb_with_camera_and_generated_indices(tmp_path: Path) -> None:
    b = Builder()
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    b.node(mesh=b.mesh(quad))
    b.doc["cameras"] = [perspective(0.5)]
    b.node(camera=0, translation=[0, 0, 3])
    path = b.write_glb(tmp_path / "quad.glb")
    scene = load_gltf(path)

    assert scene.meshes[0].indices.tolist() == [[0, 1, 2], [3, 4, 5]]
    assert scene.triangle_count == 2
    assert scene.camera is not None
    assert scene.camera.yfov == pytest.approx(0.5) and scene.camera.znear == pytest.approx(0.05)
    np.testing.assert_allclose(scene.camera.position, [0, 0, 3])


def test_hierarchy_composes_transforms_for_camera_mesh_and_light(tmp_path: Path) -> None:
    b = Builder()
    mesh = b.mesh(TRIANGLE, np.array([0, 1, 2], dtype=np.uint32))
    b.doc["cameras"] = [perspective()]
    b.doc["extensionsUsed"] = ["KHR_lights_punctual"]
    b.doc["extensions"] = {
        "KHR_lights_punctual": {
            "lights": [{"type": "directional", "color": [1.0, 0.5, 0.25], "intensity": 4.0}]
        }
    }
    # Parent: translate (0, 0, 5), rotate 90 deg about +Y. Children carry a camera, the mesh
    # (with its own scale, under a matrix-specified node) and the light (rotated -90 deg about X).
    cam = b.node(root=False, camera=0, translation=[0, 1, 0])
    scaled = np.diag([2.0, 2.0, 2.0, 1.0])
    mesh_node = b.node(root=False, mesh=mesh, matrix=scaled.T.reshape(-1).tolist())
    light = b.node(
        root=False,
        rotation=quat_axis_angle((1, 0, 0), -math.pi / 2),
        extensions={"KHR_lights_punctual": {"light": 0}},
    )
    b.node(
        translation=[0, 0, 5],
        rotation=quat_axis_angle((0, 1, 0), math.pi / 2),
        children=[cam, mesh_node, light],
    )
    b.node(mesh=mesh, translation=[10, 0, 0])  # the same mesh again at the root
    scene = load_gltf(b.write_gltf(tmp_path / "tree.gltf"))

    rot_y = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=float)  # 90 deg about +Y
    assert scene.camera is not None
    np.testing.assert_allclose(scene.camera.to_world[:3, :3], rot_y, atol=1e-12)
    np.testing.assert_allclose(scene.camera.position, [0, 1, 5], atol=1e-12)

    assert len(scene.meshes) == 1 and len(scene.instances) == 2  # one Mesh, two Instances
    first, second = (i.to_world for i in scene.instances)
    np.testing.assert_allclose(first[:3, :3], 2.0 * rot_y, atol=1e-12)
    np.testing.assert_allclose(first[:3, 3], [0, 0, 5], atol=1e-12)
    np.testing.assert_allclose(second[:3, 3], [10, 0, 0])

    # Light: -Z rotated -90 deg about X is -Y; then 90 deg about Y leaves it -Y.
    assert len(scene.lights) == 1
    np.testing.assert_allclose(scene.lights[0].direction, [0, -1, 0], atol=1e-12)
    assert scene.lights[0].irradiance == pytest.approx((4.0, 2.0, 1.0))


def test_camera_ignores_node_scale(tmp_path: Path) -> None:
    b = Builder()
    b.doc["cameras"] = [perspective()]
    b.node(camera=0, scale=[3, 3, 3], translation=[1, 2, 3])
    scene = load_gltf(b.write_gltf(tmp_path / "cam.gltf"))
    assert scene.camera is not None
    np.testing.assert_allclose(scene.camera.to_world[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(scene.camera.position, [1, 2, 3])


def test_textures_materials_and_attributes(tmp_path: Path) -> None:
    b = Builder()
    uv = np.array([[0, 0], [65535, 0], [0, 65535]], dtype=np.uint16)  # normalized ushort
    normals = np.tile(np.array([0, 0, 1], np.float32), (3, 1))
    tangents = np.tile(np.array([1, 0, 0, -1], np.float32), (3, 1))
    mesh = b.mesh(TRIANGLE, None, NORMAL=normals, TANGENT=tangents, material=0)
    b.doc["meshes"][mesh]["primitives"][0]["attributes"]["TEXCOORD_0"] = b.accessor(
        uv, normalized=True
    )
    b.node(mesh=mesh)

    pixels = np.zeros((2, 3, 4), dtype=np.uint8)
    pixels[0, :, 0] = 255  # top row red
    pixels[..., 3] = 255
    Image.fromarray(pixels).save(tmp_path / "base.png")
    Image.fromarray(np.full((4, 4, 3), 128, np.uint8)).save(tmp_path / "mr.png")
    Image.fromarray(np.full((4, 4, 3), (128, 128, 255), np.uint8)).save(tmp_path / "normal.png")
    b.doc["extensionsUsed"] = ["KHR_materials_emissive_strength"]
    b.doc["images"] = [{"uri": "base.png"}, {"uri": "mr.png"}, {"uri": "normal.png"}]
    b.doc["samplers"] = [{"wrapS": 33071, "wrapT": 33648}]
    b.doc["textures"] = [{"source": 0, "sampler": 0}, {"source": 1}, {"source": 2}]
    b.doc["materials"] = [
        {
            "name": "painted",
            "pbrMetallicRoughness": {
                "baseColorFactor": [0.5, 0.6, 0.7, 0.8],
                "baseColorTexture": {"index": 0},
                "metallicFactor": 0.25,
                "roughnessFactor": 0.75,
                "metallicRoughnessTexture": {"index": 1},
            },
            "normalTexture": {"index": 2, "scale": 0.5},
            "emissiveFactor": [1.0, 0.5, 0.0],
            "emissiveTexture": {"index": 0},
            "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 3.0}},
            "alphaMode": "MASK",
            "alphaCutoff": 0.3,
            "doubleSided": True,
        }
    ]
    path = b.write_gltf(tmp_path / "tex.gltf")
    scene = load_gltf(path)

    mesh_ = scene.meshes[0]
    np.testing.assert_allclose(mesh_.texcoords, [[0, 0], [1, 0], [0, 1]])
    np.testing.assert_array_equal(mesh_.normals, normals)
    np.testing.assert_array_equal(mesh_.tangents, tangents)

    mat = scene.materials[mesh_.material]
    assert mat.name == "painted"
    assert mat.base_color == pytest.approx((0.5, 0.6, 0.7, 0.8))
    assert (mat.metallic, mat.roughness) == pytest.approx((0.25, 0.75))
    assert mat.emissive == pytest.approx((3.0, 1.5, 0.0)) and mat.is_emissive
    assert mat.alpha_mode == AlphaMode.MASK and mat.alpha_cutoff == pytest.approx(0.3)
    assert mat.double_sided and mat.normal_scale == pytest.approx(0.5)
    assert scene.has_alpha and scene.has_textures

    base = scene.textures[mat.base_color_texture.index]
    assert base.srgb and base.pixels.shape == (2, 3, 4) and base.pixels.dtype == np.uint8
    assert base.pixels[0, 0].tolist() == [255, 0, 0, 255]  # top row first
    assert base.pixels[1, 0].tolist() == [0, 0, 0, 255]
    assert (base.wrap_s, base.wrap_t) == (33071, 33648)
    assert base.source == (tmp_path / "base.png").resolve()
    # The emissive texture shares image and colour space with base colour: one entry.
    assert mat.emissive_texture.index == mat.base_color_texture.index
    mr = scene.textures[mat.metallic_roughness_texture.index]
    nt = scene.textures[mat.normal_texture.index]
    assert not mr.srgb and not nt.srgb and (mr.wrap_s, mr.wrap_t) == (10497, 10497)
    assert nt.pixels[0, 0].tolist() == [128, 128, 255, 255]  # RGB promoted to RGBA
    assert {f.name for f in scene.files} == {"tex.gltf", "base.png", "mr.png", "normal.png"}


def test_interleaved_external_buffer_and_smooth_normals(tmp_path: Path) -> None:
    # Two triangles sharing an edge, folded 90 degrees: shared vertices average both faces.
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, -1]], dtype=np.float32)
    uv = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], dtype=np.float32)
    interleaved = np.concatenate([pos, uv], axis=1)  # stride 20 bytes
    b = Builder()
    b.doc["bufferViews"].append({"buffer": 0, "byteOffset": 0, "byteLength": 80, "byteStride": 20})
    b.bin += interleaved.tobytes()
    b.doc["accessors"] += [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 4, "type": "VEC2"},
    ]
    idx = b.accessor(np.array([0, 1, 2, 0, 1, 3], dtype=np.uint8))
    b.doc["meshes"].append(
        {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": idx}]}
    )
    b.node(mesh=0)
    path = b.write_gltf(tmp_path / "fold.gltf", buffer="fold.bin")
    scene = load_gltf(path)

    mesh = scene.meshes[0]
    np.testing.assert_array_equal(mesh.positions, pos)
    np.testing.assert_array_equal(mesh.texcoords, uv)
    assert (tmp_path / "fold.bin").resolve() in scene.files
    # Face normals +Z (area 1/2) and +Y (area 1/2): the shared edge gets their mean.
    shared = np.array([0, 1, 1]) / math.sqrt(2)
    np.testing.assert_allclose(mesh.normals[0], shared, atol=1e-6)
    np.testing.assert_allclose(mesh.normals[1], shared, atol=1e-6)
    np.testing.assert_allclose(mesh.normals[2], [0, 0, 1], atol=1e-6)
    np.testing.assert_allclose(mesh.normals[3], [0, 1, 0], atol=1e-6)


def test_point_light_warns_or_fails_in_strict_mode(tmp_path: Path) -> None:
    b = Builder()
    b.doc["extensionsUsed"] = ["KHR_lights_punctual"]
    b.doc["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "point", "name": "bulb"}]}}
    b.node(extensions={"KHR_lights_punctual": {"light": 0}})
    path = b.write_gltf(tmp_path / "point.gltf")
    with pytest.warns(UserWarning, match="bulb"):
        scene = load_gltf(path)
    assert scene.lights == []
    with pytest.raises(InputError) as exc:
        load_gltf(path, strict=True)
    assert_input_error(exc, path, "bulb", "point")


def test_unsupported_used_extension_warns(tmp_path: Path) -> None:
    b = Builder()
    b.doc["extensionsUsed"] = ["KHR_materials_clearcoat"]
    b.node(mesh=b.mesh(TRIANGLE))
    with pytest.warns(UserWarning, match="KHR_materials_clearcoat"):
        load_gltf(b.write_gltf(tmp_path / "used.gltf"))


def test_load_scene_frames_a_scene_without_camera_or_light(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE))
    path = b.write_gltf(tmp_path / "nocam.gltf")
    with pytest.warns(SceneNotice) as notices:
        scene, _ = load_scene(path)
    text = " | ".join(str(n.message) for n in notices)
    assert "no camera" in text and "--camera auto" in text and "no light source" in text
    assert scene.camera is not None and scene.camera.to_world[2, 3] > 0.0  # on +Z, looking -Z
    assert scene.env is not None and np.all(scene.env.pixels == 1.0)


# ---- broken inputs -----------------------------------------------------------------------------


def test_malformed_json(tmp_path: Path) -> None:
    path = tmp_path / "broken.gltf"
    path.write_text('{"asset": {"version": "2.0"}, "nodes": [')
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, path, "malformed JSON", "line 1")


def test_missing_bin(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE))
    path = b.write_gltf(tmp_path / "scene.gltf", buffer="geometry.bin")
    (tmp_path / "geometry.bin").unlink()
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, tmp_path / "geometry.bin", "buffer 0", "not found", "scene.gltf")


def test_missing_texture_png(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE, material=0))
    b.doc["images"] = [{"uri": "textures/wood%20grain.png"}]
    b.doc["textures"] = [{"source": 0}]
    b.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    path = b.write_gltf(tmp_path / "scene.gltf")
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, tmp_path / "textures" / "wood grain.png", "image 0", "not found")


def test_corrupt_texture_png(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE, material=0))
    (tmp_path / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n not really")
    b.doc["images"] = [{"uri": "bad.png"}]
    b.doc["textures"] = [{"source": 0}]
    b.doc["materials"] = [{"emissiveTexture": {"index": 0}}]
    with pytest.raises(InputError) as exc:
        load_gltf(b.write_gltf(tmp_path / "scene.gltf"))
    assert_input_error(exc, tmp_path / "bad.png", "cannot decode")


def test_unsupported_required_extension(tmp_path: Path) -> None:
    b = Builder()
    b.doc["extensionsUsed"] = ["KHR_draco_mesh_compression", "KHR_lights_punctual"]
    b.doc["extensionsRequired"] = ["KHR_draco_mesh_compression", "KHR_lights_punctual"]
    path = b.write_gltf(tmp_path / "draco.gltf")
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, path, "required", "KHR_draco_mesh_compression")
    assert "KHR_lights_punctual" not in exc.value.problem


def test_index_out_of_range(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE, np.array([0, 1, 3], dtype=np.uint16)))
    path = b.write_gltf(tmp_path / "oob.gltf")
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, path, "index 3", "out of bounds", "3 vertices")


def test_accessor_out_of_range(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE))
    b.doc["meshes"][0]["primitives"][0]["indices"] = 7
    path = b.write_gltf(tmp_path / "acc.gltf")
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, path, "accessors[7]", "out of range")


def test_accessor_past_end_of_buffer_view(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE))
    b.doc["accessors"][0]["count"] = 4
    path = b.write_gltf(tmp_path / "short.gltf")
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, path, "POSITION", "4 elements need 48 bytes")


def test_nan_position(tmp_path: Path) -> None:
    b = Builder()
    bad = TRIANGLE.copy()
    bad[2, 1] = np.nan
    b.node(mesh=b.mesh(bad))
    path = b.write_gltf(tmp_path / "nan.gltf")
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, path, "non-finite", "vertex 2")


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda d: d["meshes"][0]["primitives"][0].update(mode=1), ("mode 1", "unsupported")),
        (lambda d: d["accessors"][0].update(sparse={"count": 1}), ("sparse",)),
        (lambda d: d["cameras"][0].update(type="orthographic"), ("orthographic",)),
        (lambda d: d["nodes"][0].update(children=[0]), ("cycle",)),
        (lambda d: d.update(asset={"version": "1.0"}), ("version 1.0",)),
    ],
)
def test_other_rejections(tmp_path: Path, edit: Any, words: tuple[str, ...]) -> None:
    b = Builder()
    b.doc["cameras"] = [perspective()]
    b.node(mesh=b.mesh(TRIANGLE), camera=0)
    edit(b.doc)
    path = b.write_gltf(tmp_path / "bad.gltf")
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, path, *words)


def test_texcoord_2_rejected(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE, material=0))
    b.doc["materials"] = [{"normalTexture": {"index": 0, "texCoord": 2}}]
    path = b.write_gltf(tmp_path / "uv2.gltf")
    with pytest.raises(InputError) as exc:
        load_gltf(path)
    assert_input_error(exc, path, "texCoord 2")


def test_glb_image_in_buffer_view(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE, material=0))
    png = tmp_path / "embedded.png"
    Image.fromarray(np.full((2, 2, 4), (10, 20, 30, 40), np.uint8)).save(png)
    data = png.read_bytes()
    b.bin += b"\0" * (-len(b.bin) % 4)
    b.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(b.bin), "byteLength": len(data)})
    b.bin += data
    b.doc["images"] = [{"bufferView": len(b.doc["bufferViews"]) - 1, "mimeType": "image/png"}]
    b.doc["textures"] = [{"source": 0}]
    b.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    path = b.write_glb(tmp_path / "embedded.glb")
    scene = load_gltf(path)
    assert scene.files == [path]
    tex = scene.textures[0]
    assert tex.source == path and tex.srgb
    assert tex.pixels.shape == (2, 2, 4) and tex.pixels[1, 1].tolist() == [10, 20, 30, 40]


def test_oversized_texture(tmp_path: Path) -> None:
    b = Builder()
    b.node(mesh=b.mesh(TRIANGLE, material=0))
    Image.fromarray(np.zeros((1, 16385), np.uint8)).save(tmp_path / "wide.png")
    b.doc["images"] = [{"uri": "wide.png"}]
    b.doc["textures"] = [{"source": 0}]
    b.doc["materials"] = [{"pbrMetallicRoughness": {"metallicRoughnessTexture": {"index": 0}}}]
    with pytest.raises(InputError) as exc:
        load_gltf(b.write_gltf(tmp_path / "scene.gltf"))
    assert_input_error(exc, tmp_path / "wide.png", "16385x1", "exceeds")


# ---- manifests and load_scene ------------------------------------------------------------------


def _manifest_scene(tmp_path: Path) -> Path:
    b = Builder()
    b.doc["cameras"] = [perspective()]
    b.node(mesh=b.mesh(TRIANGLE), camera=0)
    (tmp_path / "assets").mkdir()
    return b.write_gltf(tmp_path / "assets" / "tri.gltf")


def test_manifest_loads_gltf_and_env(tmp_path: Path) -> None:
    from scenes.env_io import write_hdr

    gltf = _manifest_scene(tmp_path)
    write_hdr(tmp_path / "assets" / "sky.hdr", np.full((4, 8, 3), 0.5, np.float32))
    manifest_path = tmp_path / "scenes" / "tri.json"
    manifest_path.parent.mkdir()
    manifest_path.write_text(
        json.dumps(
            {
                "name": "tri",
                "gltf": "../assets/tri.gltf",
                "env": "../assets/sky.hdr",
                "env_scale": 2,
                "env_rotation_deg": 90.0,
                "spp": 16,
                "tests": ["smoke"],
            }
        )
    )
    scene, manifest = load_scene(manifest_path)
    assert manifest is not None and manifest.name == "tri" and manifest.spp == 16
    assert (manifest.width, manifest.height, manifest.max_bounces) == (64, 64, 8)
    assert manifest.directional_lights is None and manifest.tests == ["smoke"]
    assert manifest.gltf == gltf.resolve() and scene.source == gltf.resolve()
    assert scene.env is not None and scene.env.pixels.shape == (4, 8, 3)
    assert (scene.env.scale, scene.env.rotation_y_deg) == (2.0, 90.0)
    np.testing.assert_allclose(scene.env.pixels, 0.5)
    assert manifest_path in scene.files and manifest.env in scene.files

    # An explicit env replaces the manifest's file but keeps its scale and rotation.
    other = tmp_path / "other.hdr"
    write_hdr(other, np.full((4, 8, 3), 0.25, np.float32))
    scene, _ = load_scene(manifest_path, env=other)
    assert scene.env is not None and scene.env.source == other and scene.env.scale == 2.0
    np.testing.assert_allclose(scene.env.pixels, 0.25)


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ({"name": "x", "gltf": "assets/tri.gltf", "sspp": 3}, ("unknown key", "sspp")),
        ({"name": "x"}, ("missing", "gltf")),
        ({"name": "x", "gltf": "assets/tri.gltf", "spp": True}, ("'spp' must be int",)),
        ({"name": "x", "gltf": "assets/tri.gltf", "width": 0}, ("'width' 0",)),
    ],
)
def test_manifest_rejections(tmp_path: Path, content: dict[str, Any], words: tuple[str]) -> None:
    _manifest_scene(tmp_path)
    path = tmp_path / "m.json"
    path.write_text(json.dumps(content))
    with pytest.raises(InputError) as exc:
        load_scene(path)
    assert_input_error(exc, path, *words)


def test_manifest_missing_env_file_named(tmp_path: Path) -> None:
    _manifest_scene(tmp_path)
    path = tmp_path / "m.json"
    path.write_text(json.dumps({"name": "x", "gltf": "assets/tri.gltf", "env": "nope.exr"}))
    with pytest.raises(InputError) as exc:
        load_scene(path)
    assert_input_error(exc, tmp_path / "nope.exr", "not found", "env")


def test_load_scene_unknown_suffix_and_missing_file(tmp_path: Path) -> None:
    obj = tmp_path / "scene.obj"
    obj.write_text("v 0 0 0\n")
    with pytest.raises(InputError) as exc:
        load_scene(obj)
    assert_input_error(exc, obj, "unknown scene type", ".obj")
    with pytest.raises(InputError) as exc:
        load_scene(tmp_path / "absent.gltf")
    assert_input_error(exc, tmp_path / "absent.gltf", "not found")
