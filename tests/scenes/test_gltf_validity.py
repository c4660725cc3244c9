"""The loader against the glTF-Validator's error classes (KhronosGroup/glTF-Validator, its
ISSUES.md): small files written here, each with one error of a class the validator reports, in
something the rendered scene uses, must be refused with exit 2 and one line naming the problem;
files without errors must load, or be refused only for a named unsupported feature.

tests/oracle/cli/test_hostile_input.py covers size attacks, URIs, truncation and lying headers;
the rows here are the validator's other classes (sparse accessors, alignment, attribute formats,
node transforms, cameras, materials, textures, GLB versions) and valid files."""

from __future__ import annotations

import json
import struct
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import tests.helpers.hostile_inputs as h
from oracle.cli.main import main
from scenes import load_scene
from scenes.errors import InputError

Doc = dict[str, Any]


def _append(doc: Doc, folder: Path, data: bytes) -> int:
    """Append ``data`` to buffer 0 (a new bufferView, 4-aligned); returns the view index."""
    path = folder / f"{h.SCENE}.bin"
    blob = path.read_bytes()
    blob += b"\0" * (-len(blob) % 4)
    doc["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
    path.write_bytes(blob + data)
    doc["buffers"][0]["byteLength"] = len(blob) + len(data)
    return len(doc["bufferViews"]) - 1


def with_binary(edit: Callable[[Doc, Path], None]) -> Callable[[Path], Path]:
    """A maker: the valid scene, ``edit`` may append binary data to its buffer."""

    def make(folder: Path) -> Path:
        path = h.valid_scene(folder, texture=True)
        doc = json.loads(path.read_text())
        edit(doc, folder)
        path.write_text(json.dumps(doc))
        return path

    return make


def _sparse(indices: list[int], values: np.ndarray, itype: int = 5123,
            count: int | None = None) -> Callable[[Doc, Path], None]:
    def edit(doc: Doc, folder: Path) -> None:
        dtype = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32}[itype]
        iv = _append(doc, folder, np.asarray(indices, dtype).tobytes())
        vv = _append(doc, folder, np.asarray(values, np.float32).tobytes())
        acc = h.accessor(doc, "POSITION")
        acc["sparse"] = {"count": len(indices) if count is None else count,
                         "indices": {"bufferView": iv, "componentType": itype},
                         "values": {"bufferView": vv}}
        acc.pop("min", None), acc.pop("max", None)

    return edit


def _attribute(name: str, values: np.ndarray, ctype: int, type_: str,
               normalized: bool = False) -> Callable[[Doc, Path], None]:
    def edit(doc: Doc, folder: Path) -> None:
        view = _append(doc, folder, np.ascontiguousarray(values).tobytes())
        acc = {"bufferView": view, "componentType": ctype, "count": len(values), "type": type_}
        if normalized:
            acc["normalized"] = True
        doc["accessors"].append(acc)
        h.primitive(doc)["attributes"][name] = len(doc["accessors"]) - 1

    return edit


def _json(edit: Callable[[Doc], None]) -> Callable[[Doc, Path], None]:
    return lambda doc, folder: edit(doc)


def _material(doc: Doc) -> Doc:
    return doc["materials"][0]


def _base_info(doc: Doc) -> Doc:
    return _material(doc)["pbrMetallicRoughness"]["baseColorTexture"]


def _glb_version(version: int) -> Callable[[Path], Path]:
    def make(folder: Path) -> Path:
        path = h.glb_file()(folder)
        data = bytearray(path.read_bytes())
        data[4:8] = struct.pack("<I", version)
        path.write_bytes(bytes(data))
        return path

    return make


RGB = np.float32([[1, 0, 0], [0, 1, 0], [0, 0, 1]])
UV1 = np.float32([[0, 0], [1, 0], [0, 1]])

# (validator issue code, maker, words of the one-line error)
INVALID = [
    ("ACCESSOR_SPARSE_INDICES_NON_INCREASING",
     with_binary(_sparse([2, 1], np.zeros((2, 3)))), "not strictly increasing"),
    ("ACCESSOR_SPARSE_INDEX_OOB", with_binary(_sparse([0, 7], np.zeros((2, 3)))),
     "index 7 out of range"),
    ("ACCESSOR_SPARSE_COUNT_OUT_OF_RANGE",
     with_binary(_sparse([0, 1], np.zeros((2, 3)), count=9)), "count 9 must be in [1, 3]"),
    ("ACCESSOR_SPARSE_INDICES_COMPONENT_TYPE (float)",
     with_binary(lambda d, f: (_sparse([0], np.zeros((1, 3)))(d, f),
                               h.accessor(d, "POSITION")["sparse"]["indices"].update(
                                   componentType=5126))), "indices componentType 5126"),
    ("ACCESSOR_OFFSET_ALIGNMENT",
     with_binary(_json(h.setting(lambda d: h.accessor(d, "NORMAL"), byteOffset=2, count=2))),
     "not a multiple of the component size 4"),
    ("ACCESSOR_MIN_MISMATCH",
     with_binary(_json(h.setting(lambda d: h.accessor(d, "POSITION"), min=[-5, -1, 0]))),
     "declares min"),
    ("MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT (COLOR_0 VEC2)",
     with_binary(_attribute("COLOR_0", UV1, 5126, "VEC2")), "expected 3 or 4 component(s)"),
    ("MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT (COLOR_0 unnormalized)",
     with_binary(_attribute("COLOR_0", np.full((3, 4), 255, np.uint8), 5121, "VEC4")),
     "integer COLOR_0 must be normalized"),
    ("MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT (COLOR_0 byte)",
     with_binary(_attribute("COLOR_0", np.full((3, 4), 100, np.int8), 5120, "VEC4", True)),
     "not allowed for COLOR_0"),
    ("MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT", with_binary(_attribute("TEXCOORD_1", UV1[:2],
                                                                     5126, "VEC2")),
     "TEXCOORD_1 has 2 entries, POSITION has 3"),
    ("MESH_PRIMITIVE_TOO_FEW_TEXCOORDS",
     with_binary(_json(lambda d: _base_info(d).update(texCoord=1))), "reads TEXCOORD_1"),
    ("ACCESSOR_NON_FINITE (COLOR_0)",
     with_binary(_attribute("COLOR_0", np.float32([[1, 0, np.nan]] * 3), 5126, "VEC3")),
     "values in COLOR_0"),
    ("NODE_MATRIX_TRS", with_binary(_json(lambda d: d["nodes"][0].update(
        matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], translation=[1, 0, 0]))),
     "both a matrix and translation"),
    ("ROTATION_NON_UNIT", with_binary(_json(lambda d: d["nodes"][0].update(
        rotation=[0, 0, 0, 2]))), "length 2, not 1"),
    ("CAMERA_ZFAR_LEQUAL_ZNEAR", with_binary(_json(lambda d: d["cameras"][0]["perspective"].update(
        zfar=0.001))), "zfar 0.001 must be greater than znear"),
    ("CAMERA_YFOV out of (0, pi)", with_binary(_json(
        lambda d: d["cameras"][0]["perspective"].update(yfov=4.0))), "yfov 4.0 must be in"),
    ("MATERIAL alphaCutoff < 0", with_binary(_json(lambda d: _material(d).update(
        alphaMode="MASK", alphaCutoff=-1))), "alphaCutoff -1.0 must be >= 0"),
    ("MATERIAL emissiveFactor > 1", with_binary(_json(lambda d: _material(d).update(
        emissiveFactor=[2, 0, 0]))), "emissiveFactor [2, 0, 0] outside [0, 1]"),
    ("MATERIAL unknown alphaMode", with_binary(_json(lambda d: _material(d).update(
        alphaMode="CUTOUT"))), "unknown alphaMode 'CUTOUT'"),
    ("TEXTURE sampler out of range", with_binary(_json(lambda d: d["textures"][0].update(
        sampler=7))), "samplers[7], out of range"),
    ("TEXTURE source out of range", with_binary(_json(lambda d: d["textures"][0].update(
        source=5))), "images[5], out of range"),
    ("SAMPLER invalid wrap mode", with_binary(_json(lambda d: d["samplers"][0].update(
        wrapS=1234))), "unknown wrap mode 1234"),
    ("KHR_texture_transform offset not 2 numbers", with_binary(_json(lambda d: (
        d.setdefault("extensionsUsed", []).append("KHR_texture_transform"),
        _base_info(d).update(extensions={"KHR_texture_transform": {"offset": [1]}})))),
     "KHR_texture_transform offset must be 2 finite numbers"),
    ("MESH_PRIMITIVE mode 1 (lines)", with_binary(_json(h.setting(h.primitive, mode=1))),
     "mode 1 unsupported"),
    ("GLB_INVALID_VERSION", _glb_version(1), "GLB container version 1 unsupported"),
    ("UNSUPPORTED required extension (named)", with_binary(_json(lambda d: d.update(
        extensionsUsed=["KHR_materials_clearcoat"],
        extensionsRequired=["KHR_materials_clearcoat"]))), "KHR_materials_clearcoat"),
]


@pytest.mark.parametrize(("code", "make", "problem"), INVALID, ids=[r[0] for r in INVALID])
def test_invalid_file_is_refused_naming_the_problem(code, make, problem, tmp_path, capsys,
                                                    monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    path = make(tmp_path)
    argv = ["render", str(path), "--spp", "1", "--width", "4", "--height", "4",
            "-o", str(tmp_path / "out.exr")]
    code_ = main(argv)
    err = capsys.readouterr().err
    assert code_ == 2, f"{code}: exit {code_}: {err}"
    lines = err.splitlines()
    assert len(lines) == 1 and problem in lines[0], f"{code}: {err!r}"
    assert not (tmp_path / "out.exr").exists()


def _strip(mode: int) -> Callable[[Doc, Path], None]:
    def edit(doc: Doc, folder: Path) -> None:
        quad = np.float32([[-1, -1, 0], [1, -1, 0], [-1, 1, 0], [1, 1, 0]])
        view = _append(doc, folder, quad.tobytes())
        doc["accessors"].append({"bufferView": view, "componentType": 5126, "count": 4,
                                 "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]})
        prim = h.primitive(doc)
        prim.update(mode=mode, attributes={"POSITION": len(doc["accessors"]) - 1})
        prim.pop("indices")
        if mode == 6:  # a fan around vertex 0 of the same quad: 0, 1, 3, 2
            iv = _append(doc, folder, np.uint16([0, 1, 3, 2]).tobytes())
            doc["accessors"].append({"bufferView": iv, "componentType": 5123, "count": 4,
                                     "type": "SCALAR"})
            prim["indices"] = len(doc["accessors"]) - 1
        _material(doc)["pbrMetallicRoughness"].pop("baseColorTexture")

    return edit


def _two_scenes(doc: Doc) -> None:
    doc["scenes"] = [{"nodes": [1, 2]}, {"nodes": [0, 1, 2]}]
    doc["scene"] = 1


def _named_camera(doc: Doc) -> None:
    doc["cameras"].append({"name": "side", "type": "perspective",
                           "perspective": {"yfov": 0.5, "znear": 0.1}})
    doc["nodes"].append({"name": "side_node", "camera": 1, "translation": [3, 0, 0]})
    doc["scenes"][0]["nodes"].append(len(doc["nodes"]) - 1)


def _quantized_positions(doc: Doc, folder: Path) -> None:
    q = np.int16([[-32767, -32767, 0], [32767, -32767, 0], [0, 32767, 0]])
    _attribute("POSITION", q, 5122, "VEC3", normalized=True)(doc, folder)
    # int16 VEC3 = 6 bytes: vertex attributes must be 4-aligned, so the view gets a stride
    acc = h.accessor(doc, "POSITION")
    view = doc["bufferViews"][acc["bufferView"]]
    blob = bytearray((folder / f"{h.SCENE}.bin").read_bytes())
    padded = b"".join(q[i].tobytes() + b"\0\0" for i in range(3))
    blob[view["byteOffset"]:view["byteOffset"] + 18] = padded[:18]
    blob += padded[18:]
    view.update(byteLength=24, byteStride=8)
    doc["buffers"][0]["byteLength"] = len(blob)
    (folder / f"{h.SCENE}.bin").write_bytes(bytes(blob))
    acc.update(min=[-32767, -32767, 0], max=[32767, 32767, 0])
    doc["extensionsUsed"] = [*doc.get("extensionsUsed", []), "KHR_mesh_quantization"]
    doc["extensionsRequired"] = ["KHR_mesh_quantization"]


# (what, maker, check of the loaded scene, or the words of a refusal for a named feature)
VALID: list[tuple[str, Callable[[Path], Path], Callable[[Any], bool] | str]] = [
    ("COLOR_0 float RGB", with_binary(_attribute("COLOR_0", RGB, 5126, "VEC3")),
     lambda s: np.allclose(s.meshes[0].colors, np.c_[RGB, np.ones(3)])),
    ("COLOR_0 normalized u8 RGBA",
     with_binary(_attribute("COLOR_0", np.full((3, 4), 51, np.uint8), 5121, "VEC4", True)),
     lambda s: np.allclose(s.meshes[0].colors, 0.2)),
    ("COLOR_0 normalized u16 RGB",
     with_binary(_attribute("COLOR_0", np.full((3, 3), 65535, np.uint16), 5123, "VEC3", True)),
     lambda s: np.allclose(s.meshes[0].colors, 1.0)),
    ("TEXCOORD_1 read by a texture", with_binary(lambda d, f: (
        _attribute("TEXCOORD_1", UV1, 5126, "VEC2")(d, f), _base_info(d).update(texCoord=1))),
     lambda s: s.materials[0].base_color_texture.texcoord == 1
     and np.allclose(s.meshes[0].texcoords1, UV1)),
    ("KHR_texture_transform", with_binary(_json(lambda d: (
        d.setdefault("extensionsUsed", []).append("KHR_texture_transform"),
        _base_info(d).update(extensions={"KHR_texture_transform": {
            "offset": [0.5, 0.25], "scale": [2, 3]}})))),
     lambda s: np.allclose(s.materials[0].base_color_texture.transform, (2, 0, 0.5, 0, 3, 0.25))),
    ("sparse POSITION", with_binary(_sparse([1], np.float32([[2, -1, 0]]))),
     lambda s: np.allclose(s.meshes[0].positions[1], [2, -1, 0])),
    ("sparse on a zero accessor", with_binary(lambda d, f: (
        _sparse([0, 2], np.float32([[0, 0, 1], [0, 0, 1]]))(d, f),
        h.accessor(d, "NORMAL").update(sparse=h.accessor(d, "POSITION").pop("sparse")),
        h.accessor(d, "NORMAL").pop("bufferView"))),
     lambda s: np.allclose(s.meshes[0].normals[[0, 2], 2], 1.0)),
    ("KHR_mesh_quantization required", with_binary(_quantized_positions),
     lambda s: np.allclose(s.meshes[0].positions[0], [-1, -1, 0])),
    ("TRIANGLE_STRIP", with_binary(_strip(5)), lambda s: len(s.meshes[0].indices) == 2),
    ("TRIANGLE_FAN", with_binary(_strip(6)), lambda s: len(s.meshes[0].indices) == 2),
    ("scene index 1 of 2", with_binary(_json(_two_scenes)), lambda s: len(s.instances) == 1),
    ("camera by name", with_binary(_json(_named_camera)), "camera:side"),
    ("optional extension warned", with_binary(_json(lambda d: d.update(
        extensionsUsed=["KHR_materials_transmission"]))), "warn:render opaque"),
    ("orthographic camera (named unsupported)", with_binary(_json(lambda d: d["cameras"][0].update(
        type="orthographic"))), "refused:'orthographic' cameras unsupported"),
]


@pytest.mark.parametrize(("what", "make", "check"), VALID, ids=[r[0] for r in VALID])
def test_valid_file_loads(what, make, check, tmp_path) -> None:
    path = make(tmp_path)
    if isinstance(check, str) and check.startswith("refused:"):
        with pytest.raises(InputError, match=check.split(":", 1)[1]):
            load_scene(path)
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        camera = check.split(":", 1)[1] if isinstance(check, str) and check.startswith(
            "camera:") else None
        scene, _ = load_scene(path, camera=camera)
    if camera is not None:
        assert np.allclose(scene.camera.position, [3, 0, 0]) and scene.camera.yfov == 0.5
    elif isinstance(check, str):
        assert any(check.split(":", 1)[1] in str(w.message) for w in caught), what
    else:
        assert check(scene), what


@pytest.mark.parametrize(("what", "make", "check"),
                         [r for r in VALID if not (isinstance(r[2], str)
                                                   and r[2].startswith("refused:"))],
                         ids=[r[0] for r in VALID if not (isinstance(r[2], str)
                                                          and r[2].startswith("refused:"))])
def test_valid_file_decodes_alike_in_trimesh(what, make, check, tmp_path) -> None:
    """The second, independent decode (oracle/verdicts/loader/cross_decode.py) of every valid file
    agrees with the loader where trimesh decodes the feature."""
    from oracle.verdicts.loader.cross_decode import cross_decode

    report = cross_decode(make(tmp_path))
    assert report.agrees, report.mismatches
    assert "triangles" in report.compared
