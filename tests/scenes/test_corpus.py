"""The committed scene corpus (scenes/) is reproducible and well formed.

Stands alone: it reads the glTF JSON and binary itself instead of using vulkan_pt's loader.
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import OpenEXR
import pytest
from PIL import Image

from tests.helpers.paths import REPO

ROOT = REPO
SCENES = ROOT / "scenes"
GENERATED = {".gltf", ".bin", ".png", ".exr", ".json"}  # everything else in scenes/ is source
MANIFESTS = sorted(SCENES.glob("*.json"))
MANIFEST_KEYS = {
    "name": str, "gltf": str, "env": (str, type(None)), "env_scale": float,
    "env_rotation_deg": float, "width": int, "height": int, "spp": int, "max_bounces": int,
    "directional_lights": (bool, type(None)), "tests": list, "description": str,
}
COMPONENTS = {5126: (np.float32, 4), 5125: (np.uint32, 4), 5123: (np.uint16, 2),
              5122: (np.int16, 2), 5121: (np.uint8, 1), 5120: (np.int8, 1)}
NORMALIZE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def _procedural() -> ModuleType:
    sys.path.insert(0, str(ROOT))
    try:
        return importlib.import_module("scenes.procedural")
    finally:
        sys.path.remove(str(ROOT))


def _read_exr(path: Path) -> np.ndarray:
    with OpenEXR.File(str(path)) as f:
        return np.asarray(f.channels()["RGB"].pixels)


def _generated_files(d: Path) -> dict[str, Path]:
    return {p.name: p for p in d.iterdir() if p.is_file() and p.suffix in GENERATED}


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("corpus")
    subprocess.run([sys.executable, str(SCENES / "generate.py"), "--out", str(out), "--quiet"],
                   check=True, cwd=out)  # cwd elsewhere: the script must not rely on it
    return out


def test_corpus_is_committed() -> None:
    assert len(MANIFESTS) >= 10
    assert (SCENES / "default.json").is_file()
    total = sum(p.stat().st_size for p in _generated_files(SCENES).values())
    assert total < 3 * 1024 * 1024, f"corpus is {total / 2**20:.1f} MiB"


def test_regeneration_is_byte_identical(regenerated: Path) -> None:
    new, old = _generated_files(regenerated), _generated_files(SCENES)
    assert sorted(new) == sorted(old), "scenes/ is stale: rerun python scenes/generate.py"
    for name, path in new.items():
        if path.read_bytes() == old[name].read_bytes():
            continue
        hint = ""
        if path.suffix in (".png", ".exr"):  # tell a codec-version change from a content change
            load = _read_exr if path.suffix == ".exr" else (lambda p: np.asarray(Image.open(p)))
            same = np.array_equal(load(path), load(old[name]))
            hint = " (pixels identical: compressor version differs)" if same else " (pixels differ)"
        pytest.fail(f"{name} differs from the committed file{hint}")


@pytest.mark.parametrize("path", MANIFESTS, ids=lambda p: p.stem)
def test_manifest_schema(path: Path) -> None:
    m = json.loads(path.read_text())
    assert set(m) - {"validate"} == set(MANIFEST_KEYS)
    # the CI corpus of `vpt validate`: the tag and the budget go together
    assert ("validate" in m["tests"]) == ("validate" in m)
    for key, kind in MANIFEST_KEYS.items():
        assert isinstance(m[key], kind), key
        if kind is int:
            assert not isinstance(m[key], bool), key
    assert m["name"] == path.stem
    assert m["gltf"] == f"{path.stem}.gltf" and (path.parent / m["gltf"]).is_file()
    if m["env"] is not None:
        assert m["env"] == f"{path.stem}_env.exr" and (path.parent / m["env"]).is_file()
    assert 64 <= m["width"] <= 256 and 64 <= m["height"] <= 256
    assert m["spp"] >= 1 and m["max_bounces"] >= 0 and m["env_scale"] > 0
    assert m["tests"] and all(isinstance(t, str) for t in m["tests"])
    assert m["description"]


def _load_gltf(path: Path) -> tuple[dict[str, Any], list[bytes]]:
    doc = json.loads(path.read_text())
    buffers = []
    for buf in doc.get("buffers", []):
        data = (path.parent / buf["uri"]).read_bytes()
        assert len(data) == buf["byteLength"], buf["uri"]
        buffers.append(data)
    return doc, buffers


def _accessor(doc: dict[str, Any], buffers: list[bytes], index: int,
              dequantize: bool = True) -> np.ndarray:
    """The accessor's elements with sparse substitutions; normalized integers as floats unless
    ``dequantize`` is off (min / max are stated in the stored type)."""
    acc = doc["accessors"][index]
    raw = _view_rows(doc, buffers, acc, acc["bufferView"], acc.get("byteOffset", 0),
                     acc["count"], NCOMP[acc["type"]], True, f"accessor {index}")
    if "sparse" in acc:
        sp = acc["sparse"]
        idx = _view_rows(doc, buffers, sp["indices"], sp["indices"]["bufferView"],
                         sp["indices"].get("byteOffset", 0), sp["count"], 1, False,
                         f"accessor {index} sparse indices")[:, 0]
        vals = _view_rows(doc, buffers, acc, sp["values"]["bufferView"],
                          sp["values"].get("byteOffset", 0), sp["count"], raw.shape[1], False,
                          f"accessor {index} sparse values")
        assert (np.diff(idx.astype(np.int64)) > 0).all() and int(idx.max()) < len(raw)
        raw = raw.copy()
        raw[idx] = vals
    if dequantize and acc.get("normalized"):
        return np.maximum(raw / NORMALIZE[acc["componentType"]], -1.0)
    return raw


def _view_rows(doc: dict[str, Any], buffers: list[bytes], acc: dict[str, Any], view_index: int,
               offset: int, count: int, ncomp: int, strided: bool, what: str) -> np.ndarray:
    view = doc["bufferViews"][view_index]
    dtype, size = COMPONENTS[acc["componentType"]]
    index = what
    elem = size * ncomp
    stride = view.get("byteStride", elem) if strided else elem
    start = view.get("byteOffset", 0) + offset
    end = start + (count - 1) * stride + elem
    assert view.get("byteOffset", 0) + view["byteLength"] <= len(buffers[view["buffer"]])
    assert end <= view.get("byteOffset", 0) + view["byteLength"], f"accessor {index} overflows"
    assert start % size == 0, f"accessor {index} misaligned"
    raw = np.frombuffer(buffers[view["buffer"]], np.uint8, end - start, start)
    rows = np.lib.stride_tricks.as_strided(raw, (count, elem), (stride, 1))
    return np.ascontiguousarray(rows).view(dtype).reshape(count, ncomp)


GLTFS = sorted(SCENES.glob("*.gltf"))


@pytest.mark.parametrize("path", GLTFS, ids=lambda p: p.stem)
def test_gltf_structure(path: Path) -> None:
    doc, buffers = _load_gltf(path)
    assert doc["asset"]["version"] == "2.0"
    nodes = doc["nodes"]
    roots = [r for scene in doc["scenes"] for r in scene["nodes"]]  # every scene's
    children = [c for n in nodes for c in n.get("children", [])]
    assert len(set(children)) == len(children) and not set(children) & set(roots)
    assert sorted(roots + children) == list(range(len(nodes))), "every node reachable once"
    lights = doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    for n in nodes:
        assert not ("matrix" in n and {"translation", "rotation", "scale"} & n.keys())
        assert n.get("mesh", 0) < len(doc.get("meshes", [])) or "mesh" not in n
        assert "camera" not in n or n["camera"] < len(doc["cameras"])
        light = n.get("extensions", {}).get("KHR_lights_punctual", {}).get("light")
        assert light is None or light < len(lights)
        if "rotation" in n:
            assert abs(np.linalg.norm(n["rotation"]) - 1.0) < 1e-6
    # one camera, or none in a scene that tests the automatic one
    automatic = "defaults" in json.loads(path.with_suffix(".json").read_text())["tests"]
    assert sum("camera" in n for n in nodes) == (0 if automatic else 1), \
        "exactly one camera (none where the scene tests the automatic one)"
    for cam in doc.get("cameras", []):
        p = cam["perspective"]
        assert cam["type"] == "perspective" and 0 < p["yfov"] < np.pi and p["znear"] > 0
    assert all(light["type"] == "directional" for light in lights)
    for img in doc.get("images", []):
        assert (path.parent / img["uri"]).is_file(), img["uri"]
    for tex in doc.get("textures", []):
        assert tex["source"] < len(doc["images"]) and tex["sampler"] < len(doc["samplers"])
    for mat in doc.get("materials", []):
        pbr = mat["pbrMetallicRoughness"]
        refs = [pbr.get("baseColorTexture"), pbr.get("metallicRoughnessTexture"),
                mat.get("normalTexture"), mat.get("emissiveTexture")]
        assert all(r["index"] < len(doc["textures"]) for r in refs if r)
        assert mat.get("alphaMode", "OPAQUE") in ("OPAQUE", "MASK", "BLEND")
    used = set(doc.get("extensionsUsed", []))
    assert ("KHR_lights_punctual" in used) == bool(lights)
    for mesh in doc.get("meshes", []):
        for prim in mesh["primitives"]:
            assert prim.get("mode", 4) == 4 and prim["material"] < len(doc["materials"])
            attrs = {k: _accessor(doc, buffers, i) for k, i in prim["attributes"].items()}
            n = len(attrs["POSITION"])
            pos_acc = doc["accessors"][prim["attributes"]["POSITION"]]
            stored = _accessor(doc, buffers, prim["attributes"]["POSITION"], dequantize=False)
            assert np.allclose(stored.min(0), pos_acc["min"])
            assert np.allclose(stored.max(0), pos_acc["max"])
            assert all(len(a) == n for a in attrs.values())
            idx = _accessor(doc, buffers, prim["indices"])
            assert idx.size % 3 == 0 and int(idx.max()) < n, f"{mesh['name']}: bad indices"


def _triangle_frames(doc: dict[str, Any], buffers: list[bytes], prim: dict[str, Any]):
    a = {k: _accessor(doc, buffers, i).astype(np.float64) for k, i in prim["attributes"].items()}
    tri = _accessor(doc, buffers, prim["indices"]).reshape(-1, 3)
    p = a["POSITION"][tri]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    ng = np.cross(e1, e2)
    keep = np.linalg.norm(ng, axis=1) > 1e-10
    return a, tri[keep], e1[keep], e2[keep], ng[keep]


@pytest.mark.parametrize("path", GLTFS, ids=lambda p: p.stem)
def test_mesh_frames_follow_gltf(path: Path) -> None:
    """CCW winding agrees with the vertex normals; tangents run along +u, and w * cross(N, T)
    runs along -v (image-up), which is what the normal-map convention relies on."""
    doc, buffers = _load_gltf(path)
    for mesh in doc.get("meshes", []):
        for prim in mesh["primitives"]:
            a, tri, e1, e2, ng = _triangle_frames(doc, buffers, prim)
            name = mesh["name"]
            if "NORMAL" not in a:  # the loader derives smooth normals from the winding
                continue
            nrm = a["NORMAL"]
            nrm_acc = doc["accessors"][prim["attributes"]["NORMAL"]]
            quantum = 1.0 / NORMALIZE.get(nrm_acc["componentType"], 1e5)  # byte normals round
            assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=2 * quantum), name
            assert (np.einsum("ij,ij->i", ng, nrm[tri].sum(axis=1)) > 0).all(), name
            if "TANGENT" not in a:
                continue
            t = a["TANGENT"]
            assert np.allclose(np.abs(t[:, 3]), 1.0) and np.allclose(
                np.einsum("ij,ij->i", t[:, :3], nrm), 0.0, atol=1e-5), name
            uv = a["TEXCOORD_0"][tri]
            d1, d2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
            det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
            ok = np.abs(det) > 1e-12
            inv = 1.0 / det[ok]
            dpdu = (e1[ok] * d2[ok, 1:2] - e2[ok] * d1[ok, 1:2]) * inv[:, None]
            dpdv = (e2[ok] * d1[ok, 0:1] - e1[ok] * d2[ok, 0:1]) * inv[:, None]
            tv = t[tri[ok]]  # (K, 3 vertices, 4)
            assert (tv[:, :, 3] == tv[:, :1, 3]).all(), f"{name}: mixed w in a triangle"
            tt = tv.mean(axis=1)
            nn = nrm[tri[ok]].mean(axis=1)
            bit = tv[:, 0, 3:4] * np.cross(nn, tt[:, :3])
            assert (np.einsum("ij,ij->i", tt[:, :3], dpdu) > 0).all(), f"{name}: T along +u"
            assert (np.einsum("ij,ij->i", bit, -dpdv) > 0).all(), f"{name}: B along -v"


@pytest.mark.parametrize("path", sorted(SCENES.glob("*_env.exr")), ids=lambda p: p.stem)
def test_env_map(path: Path) -> None:
    env = _read_exr(path)
    assert env.dtype == np.float32 and env.ndim == 3 and env.shape[2] == 3
    h, w = env.shape[:2]
    assert w == 2 * h and w <= 256
    assert np.isfinite(env).all() and (env >= 0).all() and env.max() > 0


def test_sky_dynamic_range() -> None:
    for name in ("env_glossy", "default", "normal_map"):
        env = _read_exr(SCENES / f"{name}_env.exr").astype(np.float64)
        lum = env @ np.array([0.212671, 0.715160, 0.072169])
        assert lum.max() / lum.min() >= 1e4, name


def test_env_orientation_helpers() -> None:
    """The generator's (u, v) <-> direction map is Mitsuba's envmap one (docs/conventions.md)."""
    pg = _procedural()
    for (u, v), d in (((0.0, 0.5), (0, 0, -1)), ((0.25, 0.5), (1, 0, 0)),
                      ((0.5, 0.5), (0, 0, 1)), ((0.75, 0.5), (-1, 0, 0)),
                      ((0.3, 0.0), (0, 1, 0)), ((0.3, 1.0), (0, -1, 0))):
        assert np.allclose(pg.uv_to_direction(u, v), d, atol=1e-12)
    for u, v in ((0.1, 0.3), (0.6, 0.7), (0.9, 0.45)):
        assert np.allclose(pg.direction_to_uv(pg.uv_to_direction(u, v)), (u, v))
    dirs = pg.env_directions(8, 5)
    assert np.allclose(dirs[0], (0, 1, 0)) and np.allclose(dirs[-1], (0, -1, 0))  # align-corners
    assert np.allclose(dirs[2, 0], pg.uv_to_direction(0.5 / 8, 0.5))  # texel-centred in u
    onehot = _read_exr(SCENES / "rosetta_env_onehot_env.exr")
    (y,), (x,) = np.nonzero(onehot.max(axis=2))
    assert (x, y) == (7, 12) and onehot[y, x, 0] > onehot[y, x, 1] > onehot[y, x, 2] > 0
    ramp = _read_exr(SCENES / "rosetta_env_ramp_env.exr")
    assert np.allclose(ramp[0, :, 0], (np.arange(64) + 0.5) / 64)
    assert np.allclose(ramp[:, 0, 1], np.arange(32) / 31)
