"""Checks of the conventions the shared loader decides, each against an answer neither renderer
computes: the loader's decoded values against the Rosetta scenes' parameters
(scenes/rosetta_parameters.py), their closed forms (oracle/verdicts/loader/closed_forms.py) and
the glTF specification's words (cheap, no rendering), and the Rosetta convention scenes
rendered by the Vulkan pass against their closed-form images (``rosetta:NAME``).

Each check is a function returning a :class:`LoaderCheck`; ``CHECKS`` maps its name to it. The
loader defect catalogue (oracle/catalogues/loader.py) names, for every deliberate defect,
the checks that must reject it; the tests call the same functions on the clean loader.
"""

from __future__ import annotations

import json
import math
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import scenes
from oracle.verdicts.loader import closed_forms as cf
from scenes import load_gltf
from scenes import procedural as pg
from scenes import rosetta_parameters as rp
from scenes.gltf_builder import GltfBuilder, MaterialSpec
from scenes.model import Scene


@dataclass(frozen=True)
class LoaderCheck:
    passed: bool
    note: str


def _scenes_dir() -> Path:
    """The corpus beside the ``scenes`` package in use (a mutated copy's, under the catalogue)."""
    return Path(scenes.__file__).resolve().parent


def _corpus(name: str) -> Scene:
    return load_gltf(_scenes_dir() / f"{name}.gltf")


def _outcome(failures: list[str], what: str) -> LoaderCheck:
    return LoaderCheck(not failures, "; ".join(failures) if failures else what)


def _instances_by_mesh(scene: Scene) -> dict[str, np.ndarray]:
    """Mesh name (its glTF mesh's name) -> the to_world of its first instance."""
    out: dict[str, np.ndarray] = {}
    for inst in scene.instances:
        out.setdefault(scene.meshes[inst.mesh].name.split("/")[0], inst.to_world)
    return out


# -- texture transform ----------------------------------------------------------------------


def transform_matrices() -> LoaderCheck:
    """Each panel's KHR_texture_transform (offset, rotation, scale alone and together) as the
    closed form T R S, with R's rows (cos, sin), (-sin, cos)."""
    scene = _corpus("rosetta_texture_transform")
    panels = {p.name: p for p in cf.texture_transform_panels()}
    mirror_u = np.array([[-1.0, 0, 1], [0, 1, 0], [0, 0, 1]])
    failures = []
    for mesh in scene.meshes:
        panel = panels[mesh.name.split("/")[0]]
        ref = scene.materials[mesh.material].emissive_texture
        if ref is None:
            failures.append(f"{panel.name}: no emissive texture")
            continue
        m = np.vstack([np.reshape(ref.transform, (2, 3)), [0.0, 0.0, 1.0]])
        if ref.texcoord == 1:
            m = m @ mirror_u  # the panel's TEXCOORD_1 is (1 - u, v)
        if not np.allclose(m, panel.texture_map, atol=1e-9):
            failures.append(f"{panel.name}: loader {np.round(m[:2], 4).tolist()} vs closed form "
                            f"{np.round(panel.texture_map[:2], 4).tolist()}")
    return _outcome(failures, "6 panels' matrices are the closed form's")


def texcoord_override() -> LoaderCheck:
    """KHR_texture_transform's texCoord replaces the textureInfo's (the texcoord panel: 1)."""
    scene = _corpus("rosetta_texture_transform")
    got = {m.name.split("/")[0]: scene.materials[m.material].emissive_texture.texcoord
           for m in scene.meshes}
    want = {c.name: (1 if c.name == "texcoord" else 0)
            for c in rp.LAYOUT["rosetta_texture_transform"]}
    return _outcome([f"{k}: TEXCOORD_{got.get(k)}, want {v}" for k, v in want.items()
                     if got.get(k) != v], "the extension's texCoord 1 wins over the info's 0")


# -- materials ------------------------------------------------------------------------------


def _write_and_load(b: GltfBuilder,
                    edit: Callable[[dict[str, Any]], None] | None = None) -> Scene:
    """Write ``b`` to a temporary folder (``edit`` may change its JSON first) and load it."""
    with tempfile.TemporaryDirectory(prefix="vpt-loader-check-") as d:
        b.write(Path(d), "check")
        path = Path(d) / "check.gltf"
        if edit is not None:
            doc = json.loads(path.read_text())
            edit(doc)
            path.write_text(json.dumps(doc))
        return load_gltf(path)


def srgb_slots() -> LoaderCheck:
    """glTF 2.0: baseColorTexture and emissiveTexture are sRGB-encoded; metallicRoughness and
    normal textures are linear data."""
    b = GltfBuilder()
    tex = [b.add_texture(f"t{k}", np.full((2, 2, 3), 60 * k, np.uint8)) for k in range(4)]
    mat = b.add_material(MaterialSpec("all_slots", base_color_texture=tex[0],
                                      metallic_roughness_texture=tex[1], normal_texture=tex[2],
                                      emissive=(1.0, 1.0, 1.0), emissive_texture=tex[3]))
    quad = pg.quad(1.0, 1.0)
    b.add_node("q", mesh=b.add_mesh("q", material=mat, **quad.arrays()))
    scene = _write_and_load(b)
    m = scene.materials[0]
    want = {"baseColor": (m.base_color_texture, True),
            "metallicRoughness": (m.metallic_roughness_texture, False),
            "normal": (m.normal_texture, False), "emissive": (m.emissive_texture, True)}
    failures = []
    for slot, (ref, srgb) in want.items():
        got = None if ref is None else scene.textures[ref.index].srgb
        if got != srgb:
            failures.append(f"{slot}: sRGB {got}, want {srgb}")
    return _outcome(failures, "base colour and emissive sRGB, metallic-roughness and normal linear")


def emissive_strength() -> LoaderCheck:
    """Emission = emissiveFactor x KHR_materials_emissive_strength."""
    scene = _corpus("rosetta_materials")
    mat = next(m for m in scene.materials if m.name == "strength")
    want = tuple(f * rp.EMISSIVE_STRENGTH for f in rp.EMISSIVE_FACTOR)
    ok = np.allclose(mat.emissive, want, rtol=1e-9)
    return _outcome([] if ok else [f"emissive {mat.emissive}, want {want}"],
                    f"emissive {want} = factor x strength {rp.EMISSIVE_STRENGTH}")


def material_defaults() -> LoaderCheck:
    """The schema's defaults: alphaCutoff 0.5 (MASK), doubleSided false, baseColorFactor 1,
    metallicFactor 1, roughnessFactor 1."""
    scene = _corpus("rosetta_materials")
    mask = next(m for m in scene.materials if m.name == "mask_default_cut")
    single = next(m for m in scene.materials if m.name == "single_sided")
    b = GltfBuilder()
    mat = b.add_material(MaterialSpec("bare"))
    quad = pg.quad(1.0, 1.0)
    b.add_node("q", mesh=b.add_mesh("q", material=mat, **quad.arrays()))
    # nothing but a name: every default applies
    bare = _write_and_load(b, lambda doc: doc.update(materials=[{"name": "bare"}])).materials[0]
    failures = []
    if mask.alpha_cutoff != 0.5:
        failures.append(f"alphaCutoff default {mask.alpha_cutoff}, want 0.5")
    if single.double_sided or bare.double_sided:
        failures.append("doubleSided defaults to true, want false")
    if tuple(bare.base_color) != (1.0, 1.0, 1.0, 1.0):
        failures.append(f"baseColorFactor default {bare.base_color}, want 1")
    if (bare.metallic, bare.roughness) != (1.0, 1.0):
        failures.append(f"metallic / roughness defaults {bare.metallic} / {bare.roughness}, "
                        "want 1 / 1")
    return _outcome(failures, "alphaCutoff 0.5, doubleSided false, factors 1")


# -- geometry -------------------------------------------------------------------------------


def node_transforms() -> LoaderCheck:
    """World = parent x child; a node's local matrix is T x R x S; ``matrix`` is column-major."""
    scene = _corpus("rosetta_geometry")
    worlds = _instances_by_mesh(scene)
    p = rp.cells("rosetta_geometry")
    rz90 = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # +90 deg about +Z
    failures = []
    trs = worlds["trs"]
    if not (np.allclose(trs[:3, :3], rz90 @ np.diag(rp.TRS_SCALE), atol=1e-6)
            and np.allclose(trs[:3, 3], p["trs"].world_centre())):
        failures.append(f"TRS node: {np.round(trs[:3], 4).tolist()}, want T R S")
    x, y, z = p["matrix"].world_centre()
    mat = worlds["matrix"]
    if not (np.allclose(mat[:3, 3], (x - 0.25, y, z)) and np.allclose(
            mat[:3, :3], np.diag([0.5, 1.0, 1.0]))):
        failures.append(f"matrix node: {np.round(mat[:3], 4).tolist()}, want column-major "
                        f"translation {(x - 0.25, y, z)}")
    child = worlds["hierarchy_child"]
    parent = np.eye(4)
    parent[:3, :3], parent[:3, 3] = rz90, p["hierarchy"].world_centre()
    local = np.eye(4)
    local[:3, 3] = (0.0, 0.25, 0.0)
    if not np.allclose(child, parent @ local, atol=1e-6):
        failures.append(f"child under a rotated parent: {np.round(child[:3, 3], 4).tolist()}, "
                        f"want {np.round((parent @ local)[:3, 3], 4).tolist()}")
    return _outcome(failures, "T R S, column-major matrix, parent x child")


def normalized_ints() -> LoaderCheck:
    """Normalized integers (glTF 2.0, 3.11): unsigned c / (2^n - 1), signed max(c / (2^(n-1) - 1),
    -1), for every component type an attribute may use (KHR_mesh_quantization for positions)."""
    b = GltfBuilder()
    b.use_extension("KHR_mesh_quantization")
    mat = b.add_material(MaterialSpec("m"))
    quad = pg.quad(1.0, 1.0)
    cases = {  # name: (attribute, dtype, raw values (4, n))
        "u8": ("COLOR_0", np.uint8, np.array([[0, 51, 128, 255]] * 3).T),
        "u16": ("COLOR_0", np.uint16, np.array([[0, 1, 32768, 65535]] * 3).T),
        "i8": ("POSITION", np.int8, np.array([[-128, -127, 64, 127]] * 3).T),
        "i16": ("POSITION", np.int16, np.array([[-32768, -32767, 16384, 32767]] * 3).T),
    }
    for name, (attr, dtype, raw) in cases.items():
        if attr == "COLOR_0":
            mesh = b.add_mesh(name, quad.positions, quad.indices, mat, normals=quad.normals,
                              colors=raw.astype(dtype), encodings={attr: (dtype, True)})
        else:
            mesh = b.add_mesh(name, raw.astype(dtype), quad.indices, mat, normals=quad.normals,
                              encodings={attr: (dtype, True)})
        b.add_node(name, mesh=mesh)
    scene = _write_and_load(b)
    failures = []
    for mesh in scene.meshes:
        name = mesh.name.split("/")[0]
        attr, dtype, raw = cases[name]
        info = np.iinfo(dtype)
        want = (raw / info.max if info.min == 0 else np.maximum(raw / info.max, -1.0))
        got = mesh.colors[:, :3] if attr == "COLOR_0" else mesh.positions
        if not np.allclose(got, want, rtol=0, atol=1e-7):
            failures.append(f"{name} {attr}: {np.round(got[:, 0], 7).tolist()}, want "
                            f"{np.round(want[:, 0], 7).tolist()}")
    return _outcome(failures, "u8 / 255, u16 / 65535, i8 / 127, i16 / 32767 (clamped at -1)")


def sparse_substitution() -> LoaderCheck:
    """Sparse values replace the base at exactly the listed indices."""
    scene = _corpus("rosetta_geometry")
    mesh = next(m for m in scene.meshes if m.name.startswith("sparse/"))
    moved = list(rp.SPARSE_INDICES)
    kept = [i for i in range(len(mesh.positions)) if i not in moved]
    failures = []
    if not np.allclose(mesh.positions[moved, 0], rp.SPARSE_X):
        failures.append(f"substituted x {mesh.positions[moved, 0].tolist()}, want {rp.SPARSE_X}")
    if not np.allclose(mesh.positions[kept, 0], -0.5):
        failures.append(f"untouched x {mesh.positions[kept, 0].tolist()}, want -0.5")
    return _outcome(failures, f"vertices {moved} moved to x = {rp.SPARSE_X}, the rest kept")


def camera_yfov() -> LoaderCheck:
    """A perspective camera's yfov is the vertical field of view in radians; an identity node
    puts it at the origin looking along -Z."""
    failures = []
    for name in rp.LAYOUT:
        cam = _corpus(name).camera
        if cam is None or not math.isclose(cam.yfov, rp.YFOV, rel_tol=1e-9):
            failures.append(f"{name}: yfov {None if cam is None else cam.yfov}, want {rp.YFOV}")
        elif not np.allclose(cam.to_world, np.eye(4)):
            failures.append(f"{name}: camera pose is not the identity")
    return _outcome(failures, "yfov pi/2 radians, identity pose")


# -- the second decode -----------------------------------------------------------------------


def cross_decode_corpus() -> LoaderCheck:
    """Every corpus glTF decoded a second time by trimesh (oracle/verdicts/loader/cross_decode.py)
    agrees with the loader, world space, where trimesh decodes the feature."""
    from oracle.verdicts.loader.cross_decode import cross_decode

    failures = []
    files = sorted(_scenes_dir().glob("*.gltf"))
    for path in files:
        report = cross_decode(path)
        failures += [f"{path.stem}: {m}" for m in report.mismatches[:2]]
    return _outcome(failures, f"{len(files)} corpus files agree with trimesh")


# -- rendered -------------------------------------------------------------------------------


def _rosetta(name: str) -> Callable[[], LoaderCheck]:
    def check() -> LoaderCheck:
        from oracle.verdicts.loader.rosetta import judge_scene

        verdict = judge_scene(_scenes_dir() / f"{name}.json")
        bad = [f"{p.panel} (worst error {p.worst_error:.3g}, p = {p.p_value:.3g})"
               for p in verdict.panels if not p.passed]
        if verdict.invalid_samples:
            bad.append(f"{verdict.invalid_samples} NaN / Inf / negative samples")
        return _outcome(bad, f"{len(verdict.panels)} panels meet the closed form")

    check.__doc__ = f"The Vulkan replicates of {name} against its closed-form image."
    return check


CHECKS: dict[str, Callable[[], LoaderCheck]] = {
    "transform_matrices": transform_matrices,
    "texcoord_override": texcoord_override,
    "srgb_slots": srgb_slots,
    "emissive_strength": emissive_strength,
    "material_defaults": material_defaults,
    "node_transforms": node_transforms,
    "normalized_ints": normalized_ints,
    "sparse_substitution": sparse_substitution,
    "camera_yfov": camera_yfov,
    "cross_decode": cross_decode_corpus,
    **{f"rosetta:{name}": _rosetta(name) for name in cf.PANELS},
}


def run_check(name: str) -> LoaderCheck:
    """A check's outcome; a loader that raises on the check's input fails it, with the error."""
    try:
        return CHECKS[name]()
    except Exception as exc:  # a defect may make the loader refuse valid input: that is caught
        return LoaderCheck(False, f"{type(exc).__name__}: {exc}")
