"""A second, independent decode of a glTF file (trimesh's reader, written by others) compared
with what the shared loader made of it, flattened to world space: triangle count and winding,
positions, normals, TEXCOORD_0, COLOR_0, material factors, which image each texture slot binds,
camera pose and yfov.

Why trimesh: a pure-Python reader of its own (not a JSON parser we would flatten ourselves),
installable from PyPI with no native library, that resolves the node graph, the default scene,
TRS and column-major matrices, strides, images and perspective cameras. What it does not decode
(sparse substitution, dequantization of normalized or KHR_mesh_quantization integers, tangents,
TEXCOORD_1, KHR_texture_transform, KHR_materials_emissive_strength) is left out of the
comparison where a file uses it, listed in ``CrossDecode.lacking`` and covered by the Rosetta
scenes and the loader checks instead (docs/gltf-features.md, its table of the second decode).

The contract: ``cross_decode(path)`` returns a :class:`CrossDecode` whose ``mismatches`` is
empty when both decodes agree within float tolerance; it raises nothing for a file both read.
"""

from __future__ import annotations

import json
import math
import struct
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scenes import load_gltf
from scenes.model import Material, Scene

POSITION_TOLERANCE = 1e-5  # relative to the scene's extent: float32 vertex data, float64 nodes
DIRECTION_TOLERANCE = 1e-4  # unit normals after the inverse-transpose, float32 input
FACTOR_TOLERANCE = 0.6 / 255  # trimesh stores baseColorFactor as 8-bit
_SLOTS = (("base_color_texture", "baseColorTexture"),
          ("metallic_roughness_texture", "metallicRoughnessTexture"),
          ("normal_texture", "normalTexture"), ("emissive_texture", "emissiveTexture"))


@dataclass
class CrossDecode:
    path: Path
    triangles: int = 0  # compared (world-space) triangles
    meshes_compared: list[str] = field(default_factory=list)
    lacking: dict[str, list[str]] = field(default_factory=dict)  # feature -> meshes/materials
    compared: list[str] = field(default_factory=list)  # what was compared
    mismatches: list[str] = field(default_factory=list)

    @property
    def agrees(self) -> bool:
        return not self.mismatches


def _document(path: Path) -> dict[str, Any]:
    data = path.read_bytes()
    if data[:4] == b"glTF":
        length, _ = struct.unpack_from("<II", data, 12)
        return json.loads(data[20:20 + length].decode("utf-8-sig").rstrip(" \x00"))
    return json.loads(data.decode("utf-8-sig"))


def _accessor_plain(doc: dict[str, Any], index: int | None) -> bool:
    """Float data without sparse substitution: what trimesh decodes as glTF means it."""
    if index is None:
        return True
    acc = doc["accessors"][index]
    return acc.get("componentType") == 5126 and "sparse" not in acc


def _lacks(report: CrossDecode, feature: str, where: str) -> None:
    report.lacking.setdefault(feature, [])
    if where not in report.lacking[feature]:
        report.lacking[feature].append(where)


def _mesh_support(doc: dict[str, Any], report: CrossDecode) -> dict[str, dict[str, bool]]:
    """glTF mesh name -> which attributes trimesh decodes faithfully for every primitive."""
    support: dict[str, dict[str, bool]] = {}
    for i, mesh in enumerate(doc.get("meshes", [])):
        name = mesh.get("name") or f"mesh{i}"
        ok = {"geometry": True, "uv": True, "color": True}
        prims = mesh.get("primitives", [])
        if len(prims) != 1:
            ok = dict.fromkeys(ok, False)
            _lacks(report, "several primitives in one mesh (named per primitive)", name)
        for prim in prims:
            attrs = prim.get("attributes", {})
            for attr, key in (("POSITION", "geometry"), ("NORMAL", "geometry"),
                              ("TEXCOORD_0", "uv"), ("COLOR_0", "color")):
                if not _accessor_plain(doc, attrs.get(attr)):
                    ok[key] = False
                    acc = doc["accessors"][attrs[attr]]
                    kind = ("sparse accessors" if "sparse" in acc
                            else "normalized / quantized integers")
                    _lacks(report, kind, f"{name} {attr}")
            if "NORMAL" not in attrs:
                ok["geometry"] = False  # trimesh computes its own normals; ours are area-weighted
                _lacks(report, "normals of a mesh without NORMAL", name)
            if prim.get("mode", 4) != 4:
                ok["geometry"] = False
                _lacks(report, "strips and fans", name)
            if "TANGENT" in attrs:
                _lacks(report, "TANGENT", name)
            if "TEXCOORD_1" in attrs:
                _lacks(report, "TEXCOORD_1", name)
        support[name] = ok
    return support


def _canonical(tri: np.ndarray) -> int:
    """Rotation that puts the lexicographically smallest corner first (keeps the winding)."""
    order = sorted(range(3), key=lambda k: tuple(tri[k]))
    return order[0]


def _records(corners: list[np.ndarray], extent: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """Triangles (T, 3, 3) plus attribute arrays (T, 3, k), each rotated to its canonical first
    corner and sorted by position, so two decodes line up triangle by triangle."""
    pos = np.concatenate([c[0] for c in corners]) if corners else np.zeros((0, 3, 3))
    attrs = [np.concatenate([c[k] for c in corners]) for k in range(1, len(corners[0]))] \
        if corners else []
    q = np.round(pos / (extent * 1e-4)).astype(np.int64)
    shift = np.array([_canonical(t) for t in q], dtype=np.int64)
    idx = (shift[:, None] + np.arange(3)[None]) % 3
    take = np.arange(len(pos))[:, None]
    q, pos = q[take, idx], pos[take, idx]
    attrs = [a[take, idx] for a in attrs]
    order = np.lexsort(q.reshape(len(q), -1).T[::-1])
    return pos[order], [a[order] for a in attrs]


def _world_normals(m: np.ndarray, n: np.ndarray) -> np.ndarray:
    w = n.astype(np.float64) @ np.linalg.inv(m[:3, :3])  # (M^-T n)^T = n^T M^-1
    length = np.linalg.norm(w, axis=1, keepdims=True)
    return w / np.where(length > 0, length, 1.0)


def _ours(scene: Scene, support: dict[str, dict[str, bool]]) -> list[list[np.ndarray]]:
    out = []
    for inst in scene.instances:
        mesh = scene.meshes[inst.mesh]
        name = mesh.name.rsplit("/", 1)[0]
        if not support.get(name, {}).get("geometry", False):
            continue
        m = inst.to_world
        p = mesh.positions.astype(np.float64) @ m[:3, :3].T + m[:3, 3]
        n = _world_normals(m, mesh.normals)
        tri = mesh.indices.astype(np.int64)
        uv = mesh.texcoords if mesh.texcoords is not None and support[name]["uv"] \
            else np.full((len(p), 2), np.nan)
        col = mesh.colors if mesh.colors is not None and support[name]["color"] \
            else np.full((len(p), 4), np.nan)
        mat = np.full((len(p), 1), float(mesh.material))
        out.append([p[tri], n[tri], np.asarray(uv, np.float64)[tri],
                    np.asarray(col, np.float64)[tri], mat[tri]])
    return out


def _theirs(tm: Any, support: dict[str, dict[str, bool]],
            materials: list[Any]) -> list[list[np.ndarray]]:
    out = []
    for node in tm.graph.nodes_geometry:
        m, key = tm.graph[node]
        if not support.get(key, {}).get("geometry", False):
            continue
        g = tm.geometry[key]
        p = np.asarray(g.vertices, np.float64) @ m[:3, :3].T + m[:3, 3]
        n = _world_normals(m, np.asarray(g.vertex_normals))
        tri = np.asarray(g.faces, np.int64)
        vis = g.visual
        uv = getattr(vis, "uv", None)
        if uv is not None and support[key]["uv"]:
            uv = np.c_[uv[:, 0], 1.0 - uv[:, 1]]  # trimesh flips v; glTF's v points down
        else:
            uv = np.full((len(p), 2), np.nan)
        col = getattr(vis, "vertex_attributes", {}).get("color")
        if col is not None and support[key]["color"]:
            col = np.asarray(col, np.float64)
            col = np.c_[col, np.ones(len(col))] if col.shape[1] == 3 else col
        else:
            col = np.full((len(p), 4), np.nan)
        material = getattr(vis, "material", None)
        if material not in materials:
            materials.append(material)
        mat = np.full((len(p), 1), float(materials.index(material)))
        out.append([p[tri], n[tri], uv[tri], col[tri], mat[tri]])
    return out


def _image(img: Any) -> np.ndarray | None:
    return None if img is None else np.asarray(img.convert("RGBA"), dtype=np.uint8)


def _compare_material(ours: Material, theirs: Any, scene: Scene, doc_mat: dict[str, Any],
                      report: CrossDecode) -> None:
    label = f"material {ours.name}"
    if theirs is None:
        report.mismatches.append(f"{label}: trimesh has no material")
        return
    base = np.asarray(theirs.baseColorFactor if theirs.baseColorFactor is not None
                      else [255] * 4, np.float64)
    base = base / 255.0 if base.dtype.kind in "ui" or base.max() > 1.0 else base
    checks = [("baseColorFactor", np.asarray(ours.base_color), base, FACTOR_TOLERANCE),
              ("metallicFactor", ours.metallic, 1.0 if theirs.metallicFactor is None
               else theirs.metallicFactor, 1e-6),
              ("roughnessFactor", ours.roughness, 1.0 if theirs.roughnessFactor is None
               else theirs.roughnessFactor, 1e-6)]
    if "KHR_materials_emissive_strength" in doc_mat.get("extensions", {}):
        _lacks(report, "KHR_materials_emissive_strength", label)
    else:
        emissive = np.zeros(3) if theirs.emissiveFactor is None else theirs.emissiveFactor
        checks.append(("emissiveFactor", np.asarray(ours.emissive), np.asarray(emissive), 1e-6))
    for what, a, b, tol in checks:
        if not np.allclose(a, b, atol=tol, rtol=0):
            report.mismatches.append(f"{label}: {what} {np.round(a, 5).tolist()} (loader) vs "
                                     f"{np.round(b, 5).tolist()} (trimesh)")
    mode = theirs.alphaMode or "OPAQUE"
    if mode != ours.alpha_mode.name:
        report.mismatches.append(f"{label}: alphaMode {ours.alpha_mode.name} vs {mode}")
    if theirs.alphaCutoff is not None and not math.isclose(theirs.alphaCutoff,
                                                           ours.alpha_cutoff):
        report.mismatches.append(f"{label}: alphaCutoff {ours.alpha_cutoff} vs "
                                 f"{theirs.alphaCutoff}")
    if bool(theirs.doubleSided) != ours.double_sided:
        report.mismatches.append(f"{label}: doubleSided {ours.double_sided} vs "
                                 f"{theirs.doubleSided}")
    for attr, key in _SLOTS:
        ref = getattr(ours, attr)
        img = _image(getattr(theirs, key, None))
        mine = None if ref is None else scene.textures[ref.index].pixels
        if (mine is None) != (img is None):
            who = "the loader" if img is None else "trimesh"
            report.mismatches.append(f"{label}: {key} bound by {who} only")
        elif mine is not None and img is not None and (
                mine.shape != img.shape or not np.array_equal(mine, img)):
            report.mismatches.append(f"{label}: {key} binds different images")
        if ref is not None and (ref.texcoord != 0 or tuple(ref.transform) != (1, 0, 0, 0, 1, 0)):
            _lacks(report, "KHR_texture_transform / texCoord 1", f"{label} {key}")


def _compare_camera(scene: Scene, doc: dict[str, Any], tm: Any, report: CrossDecode) -> None:
    camera_nodes = [n for n in doc.get("nodes", []) if "camera" in n]
    if scene.camera is None or len(camera_nodes) != 1 or not tm.has_camera:
        return
    report.compared.append("camera yfov")
    yfov = math.radians(float(tm.camera.fov[1]))
    if not math.isclose(yfov, scene.camera.yfov, rel_tol=1e-6):
        report.mismatches.append(f"camera yfov {scene.camera.yfov} (loader) vs {yfov} (trimesh)")
    # trimesh replaces the camera's node by a node of its own whose transform is the glTF node's
    # local matrix (its parents are dropped: trimesh 4.x-5.x), so the parent's world transform
    # comes from trimesh's graph, the node's own from its camera_transform.
    nodes = doc.get("nodes", [])
    index = nodes.index(camera_nodes[0])
    parents = [n.get("name") for n in nodes if index in n.get("children", [])]
    if parents and parents[0] not in tm.graph.nodes:
        _lacks(report, "camera pose (unnamed parent node)", "camera")
        return
    report.compared.append("camera pose")
    pose = np.asarray(tm.camera_transform, np.float64)
    if parents:
        pose = np.asarray(tm.graph[parents[0]][0], np.float64) @ pose
    rotation = pose[:3, :3] / np.linalg.norm(pose[:3, :3], axis=0, keepdims=True)
    if not (np.allclose(rotation, scene.camera.to_world[:3, :3], atol=1e-6)
            and np.allclose(pose[:3, 3], scene.camera.to_world[:3, 3], atol=1e-6)):
        report.mismatches.append("camera pose differs")


def cross_decode(path: Path) -> CrossDecode:
    import trimesh

    path = Path(path)
    report = CrossDecode(path)
    doc = _document(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = load_gltf(path)
    tm = trimesh.load(str(path), force="scene", process=False)
    support = _mesh_support(doc, report)
    materials: list[Any] = []
    ours, theirs = _ours(scene, support), _theirs(tm, support, materials)
    n_ours, n_theirs = sum(len(c[0]) for c in ours), sum(len(c[0]) for c in theirs)
    report.compared.append("triangles")
    if n_ours != n_theirs:
        report.mismatches.append(f"{n_ours} world triangles (loader) vs {n_theirs} (trimesh)")
        return report
    if not n_ours:
        return report
    extent = float(max(np.ptp(np.concatenate([c[0].reshape(-1, 3) for c in ours]), axis=0).max(),
                       1e-9))
    p0, a0 = _records(ours, extent)
    p1, a1 = _records(theirs, extent)
    report.triangles = n_ours
    if not np.allclose(p0, p1, atol=POSITION_TOLERANCE * extent, rtol=0):
        worst = float(np.abs(p0 - p1).max())
        report.mismatches.append(f"world positions / winding differ (worst {worst:.3g})")
        return report
    for what, k, tol in (("normals", 0, DIRECTION_TOLERANCE), ("TEXCOORD_0", 1, 1e-6),
                         ("COLOR_0", 2, 1e-6)):
        a, b = a0[k], a1[k]
        both = ~(np.isnan(a) | np.isnan(b))
        if np.isnan(a).any() != np.isnan(b).any() and what != "normals":
            one = "loader" if not np.isnan(a).all() else "trimesh"
            if not (np.isnan(a).all() or np.isnan(b).all()):
                report.mismatches.append(f"{what}: present on different triangles")
                continue
            if np.isnan(a).all() != np.isnan(b).all():
                report.mismatches.append(f"{what}: only the {one} has it")
                continue
        if both.any():
            report.compared.append(what)
            if not np.allclose(a[both], b[both], atol=tol, rtol=0):
                report.mismatches.append(f"{what} differ (worst "
                                         f"{float(np.abs(a[both] - b[both]).max()):.3g})")
    pairs = {(int(x), int(y)) for x, y in zip(a0[3][:, 0, 0], a1[3][:, 0, 0], strict=True)}
    doc_materials = doc.get("materials", [])
    by_name = {m.get("name"): m for m in doc_materials}
    for ours_index, theirs_index in sorted(pairs):
        mat = scene.materials[ours_index]
        _compare_material(mat, materials[theirs_index], scene, by_name.get(mat.name, {}), report)
    report.compared.append("materials")
    _compare_camera(scene, doc, tm, report)
    report.meshes_compared = sorted(k for k, v in support.items() if v["geometry"])
    return report
