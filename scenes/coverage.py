"""Which renderer paths the scene corpus reaches: SCENE_DATA_FEATURES, each detected from one
scene's data.

A detector sees one scene's ``SceneFacts``: the loaded model, its manifest, the glTF JSON (for
what the model folds away, e.g. emissive strength), the specialization constants the Vulkan pass
compiles for it (computed by the caller: this package does not import the renderer) and a
geometric probe of what camera, bounce and shadow rays hit (scenes/probe.py, coarse by design).

``covers`` ties features to what the loader and the pass accept (texture slots, alpha modes,
wrap modes, extensions, specialization constants): tests/scenes/test_coverage.py derives those lists
from the code and fails when one of them has no feature, so a new loader feature needs a
feature here, and then a scene.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from scenes import load_scene
from scenes.manifest import Manifest
from scenes.model import IDENTITY_UV, AlphaMode, Material, Scene, TextureRef
from scenes.probe import Probe, probe
from scenes.settings import DEFAULT_MAX_BOUNCES as DEFAULT_BOUNCES

REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT = 10497, 33071, 33648


@dataclass
class SceneFacts:
    name: str
    path: Path
    scene: Scene
    manifest: Manifest
    gltf: dict[str, Any]
    spec: dict[str, bool]
    probe: Probe

    def seen(self) -> set[int]:
        """Instances that camera or bounce rays hit (on either face)."""
        return self.probe.hit("camera") | self.probe.hit("bounce")

    def seen_materials(self, kinds: Sequence[str] = ("camera", "bounce")) -> list[Material]:
        ids = set().union(*(self.probe.hit(k) for k in kinds))
        return [self.material_of(i) for i in sorted(ids)]

    def material_of(self, instance: int) -> Material:
        return self.scene.materials[self.scene.meshes[self.scene.instances[instance].mesh].material]

    def gltf_material(self, material: Material) -> dict[str, Any]:
        """The glTF JSON of a model material, matched by name (the loader keeps names; unnamed
        ones become ``material{index}``)."""
        for i, m in enumerate(self.gltf.get("materials", [])):
            if (m.get("name") or f"material{i}") == material.name:
                return m
        return {}


@dataclass(frozen=True)
class Feature:
    name: str
    description: str
    detect: Callable[[SceneFacts], bool]
    covers: tuple[str, ...] = ()  # loader / pass options this feature stands for
    gap: str = ""  # why no validate scene can reach it (shown in the table; CI tolerates it)


def scene_facts(path: Path, spec_of: Callable[[Scene, Manifest], dict[str, bool]],
                rays: int = 1024) -> SceneFacts:
    """``rays`` camera rays on a grid with the aspect ratio of the validate budget's image."""
    scene, manifest = load_scene(path)
    assert manifest is not None, "coverage reads manifests, not bare glTF files"
    spec = spec_of(scene, manifest)
    size = manifest.validate or manifest
    aspect = size.width / size.height
    width = max(1, round(math.sqrt(rays * aspect)))
    height = max(1, round(rays / width))
    return SceneFacts(manifest.name, Path(path), scene, manifest,
                      json.loads(manifest.gltf.read_text(encoding="utf-8")), spec,
                      probe(scene, spec, manifest.max_bounces, width, height))


# -- detectors ------------------------------------------------------------------------------------


def _spec(name: str, value: bool) -> Feature:
    return Feature(f"spec {name}={int(value)}",
                   f"specialization constant {name} compiled as {str(value).lower()}",
                   lambda f: f.spec[name] == value, (f"spec:{name}={int(value)}",))


def _textured(slot: str) -> Callable[[SceneFacts], bool]:
    return lambda f: any(getattr(m, slot) is not None for m in f.seen_materials())


def _wrapped(mode: int) -> Callable[[SceneFacts], bool]:
    """A hit mesh samples a texture with this wrap mode at uvs outside [0, 1], where the mode
    matters (inside, only the bilinear footprint at the very edge would)."""
    def detect(f: SceneFacts) -> bool:
        for i in f.seen():
            mesh = f.scene.meshes[f.scene.instances[i].mesh]
            mat = f.scene.materials[mesh.material]
            refs = [getattr(mat, s) for s in TEXTURE_SLOTS]
            wraps = {(f.scene.textures[r.index].wrap_s, f.scene.textures[r.index].wrap_t)
                     for r in refs if r is not None}
            uv = mesh.texcoords
            if uv is None or not wraps:
                continue
            outside = bool(((uv < 0) | (uv > 1)).any())
            if outside and any(mode in w for w in wraps):
                return True
        return False
    return detect


def _alpha(mode: AlphaMode, kind: str) -> Callable[[SceneFacts], bool]:
    return lambda f: any(m.alpha_mode == mode for m in f.seen_materials((kind,)))


def _sided(double: bool, back: bool) -> Callable[[SceneFacts], bool]:
    def detect(f: SceneFacts) -> bool:
        faces = f.probe.back if back else f.probe.front
        ids = faces["camera"] | faces["bounce"]
        return any(f.material_of(i).double_sided == double for i in ids)
    return detect


def _emissive(texture: bool, strength: bool) -> Callable[[SceneFacts], bool]:
    def detect(f: SceneFacts) -> bool:
        for m in f.seen_materials():
            ext = f.gltf_material(m).get("extensions", {}).get("KHR_materials_emissive_strength")
            has_strength = ext is not None and float(ext.get("emissiveStrength", 1.0)) != 1.0
            if (m.is_emissive and (m.emissive_texture is not None) == texture
                    and has_strength == strength):
                return True
        return False
    return detect


def _normal_scale(unit: bool) -> Callable[[SceneFacts], bool]:
    return lambda f: any(m.normal_texture is not None and (m.normal_scale == 1.0) == unit
                         for m in f.seen_materials())


def _tangent_sign(sign: float) -> Callable[[SceneFacts], bool]:
    def detect(f: SceneFacts) -> bool:
        for i in f.seen():
            mesh = f.scene.meshes[f.scene.instances[i].mesh]
            mat = f.scene.materials[mesh.material]
            if mat.normal_texture is not None and mesh.tangents is not None:
                if bool((np.sign(mesh.tangents[:, 3]) == sign).any()):
                    return True
        return False
    return detect


def _linear(f: SceneFacts, i: int) -> np.ndarray:
    return np.asarray(f.scene.instances[i].to_world, dtype=np.float64)[:3, :3]


def _mirrored(f: SceneFacts) -> bool:
    return any(np.linalg.det(_linear(f, i)) < 0 for i in f.seen())


def _nonuniform(f: SceneFacts) -> bool:
    def unequal(m: np.ndarray) -> bool:
        s = np.linalg.svd(m, compute_uv=False)
        return bool(s[0] - s[-1] > 1e-6 * s[0])
    return any(unequal(_linear(f, i)) for i in f.seen())


def _bounces(n: int) -> Callable[[SceneFacts], bool]:
    # A path length only means something when the camera sees a surface.
    return lambda f: f.manifest.max_bounces == n and bool(f.probe.hit("camera"))


TEXTURE_SLOTS = ("base_color_texture", "metallic_roughness_texture", "normal_texture",
                 "emissive_texture")
SPEC_CONSTANTS = ("HAS_ENV", "ENV_NEE", "HAS_LIGHTS", "HAS_TEXTURES", "HAS_ALPHA", "USE_PCG",
                  "WRITE_AUX", "HAS_NORMAL_TEXTURES", "HAS_EMISSIVE_TEXTURES")
_PCG_GAP = ("a run option, not a scene's: the manifests name no sampler, so the corpus is "
            "validated with Sobol; `vpt validate --sampler pcg` compiles USE_PCG=1 and "
            "compares it with Mitsuba (the validate tests' test_pcg_sampler_agrees_with_mitsuba"
            ", on cornell, with its firefly-clamp companion)")
_AUX_GAP = ("vpt validate's replicates skip the aux albedo / normal images (OIDN's guides), "
            "which add nothing to the radiance; WRITE_AUX=1 is rendered by vpt render and "
            "tests/vulkan_pt/test_render_smoke.py, and tests/vulkan_pt/test_accumulation.py "
            "compares the radiance of both")
_GAPS = {"USE_PCG": _PCG_GAP, "WRITE_AUX": _AUX_GAP}  # constants no validate scene sets to 1

def _seen_texture_refs(f: SceneFacts) -> list[TextureRef]:
    refs = []
    for m in f.seen_materials():
        for ref in (m.base_color_texture, m.metallic_roughness_texture, m.normal_texture,
                    m.emissive_texture):
            if ref is not None:
                refs.append(ref)
    return refs


def _vertex_colours(f: SceneFacts) -> bool:
    return any(f.scene.meshes[f.scene.instances[i].mesh].colors is not None for i in f.seen())


SCENE_DATA_FEATURES: list[Feature] = [
    *(_spec(c, v) if not (v and c in _GAPS) else
      Feature(f"spec {c}=1", f"specialization constant {c} compiled as true",
              lambda f, c=c: f.spec[c], (f"spec:{c}=1",), gap=_GAPS[c])
      for c in SPEC_CONSTANTS for v in (False, True)),
    *(Feature(f"path length {n}", f"max_bounces = {n} with a surface in camera", _bounces(n))
      for n in (1, 2, 3)),
    Feature(f"path length default ({DEFAULT_BOUNCES})",
            f"max_bounces = {DEFAULT_BOUNCES} (the manifest default), a surface in camera",
            _bounces(DEFAULT_BOUNCES)),
    *(Feature(f"texture {slot.removesuffix('_texture').replace('_', ' ')}",
              f"a {slot} on a surface camera or bounce rays hit", _textured(slot),
              (f"texture:{slot}",))
      for slot in TEXTURE_SLOTS),
    *(Feature(f"wrap {label}", f"a texture with wrap mode {label} sampled at uvs outside [0, 1]",
              _wrapped(mode), (f"wrap:{mode}",))
      for mode, label in ((REPEAT, "REPEAT"), (CLAMP_TO_EDGE, "CLAMP_TO_EDGE"),
                          (MIRRORED_REPEAT, "MIRRORED_REPEAT"))),
    Feature("normal scale = 1", "a normal-mapped surface with normalTexture scale 1, hit",
            _normal_scale(True)),
    Feature("normal scale != 1", "a normal-mapped surface with normalTexture scale != 1, hit",
            _normal_scale(False)),
    Feature("tangent w = +1", "a normal-mapped surface whose tangents have w = +1, hit",
            _tangent_sign(1.0)),
    Feature("tangent w = -1", "a normal-mapped surface whose tangents have w = -1 (mirrored "
            "uvs), hit", _tangent_sign(-1.0)),
    *(Feature(f"{mode.name} in {kind}", f"a {mode.name} surface is the first hit of a {kind} ray",
              _alpha(mode, kind), (f"alpha:{mode.name}",))
      for mode in (AlphaMode.MASK, AlphaMode.BLEND) for kind in ("camera", "bounce", "shadow")),
    *(Feature(f"{'double' if d else 'single'}-sided {'back' if b else 'front'}",
              f"a {'double' if d else 'single'}-sided surface's {'back' if b else 'front'} face "
              "hit by a camera or bounce ray", _sided(d, b))
      for d in (False, True) for b in (False, True)),
    *(Feature(f"emissive{' texture' if t else ''}{' strength' if s else ''}"
              + ("" if t or s else " factor only"),
              f"an emitter {'with' if t else 'without'} emissiveTexture and "
              f"{'with' if s else 'without'} KHR_materials_emissive_strength != 1, hit",
              _emissive(t, s), ("ext:KHR_materials_emissive_strength",) if s else ())
      for t in (False, True) for s in (False, True)),
    Feature("mirrored instance", "an instance with a negative determinant, hit", _mirrored),
    Feature("non-uniform scale", "an instance with unequal singular values, hit", _nonuniform),
    Feature("directional + env", "directional lights on with an environment",
            lambda f: f.spec["HAS_LIGHTS"] and f.spec["HAS_ENV"], ("ext:KHR_lights_punctual",)),
    Feature("directional, no env", "directional lights on without an environment",
            lambda f: f.spec["HAS_LIGHTS"] and not f.spec["HAS_ENV"],
            ("ext:KHR_lights_punctual",)),
    Feature("env rotated", "env_rotation_deg != 0",
            lambda f: f.scene.env is not None and f.scene.env.rotation_y_deg != 0.0),
    Feature("env scaled", "env_scale != 1",
            lambda f: f.scene.env is not None and f.scene.env.scale != 1.0),
    Feature("vertex colour", "a mesh with COLOR_0, hit", _vertex_colours),
    Feature("TEXCOORD_1", "a texture read through texCoord 1, on a surface hit",
            lambda f: any(r.texcoord == 1 for r in _seen_texture_refs(f))),
    Feature("texture transform", "a KHR_texture_transform that is not the identity, hit",
            lambda f: any(r.transform != IDENTITY_UV for r in _seen_texture_refs(f)),
            ("ext:KHR_texture_transform",)),
    Feature("quantized attributes", "KHR_mesh_quantization attributes in the file",
            lambda f: "KHR_mesh_quantization" in f.gltf.get("extensionsUsed", []),
            ("ext:KHR_mesh_quantization",)),
    Feature("sparse accessor", "an accessor with sparse substitutions",
            lambda f: any("sparse" in a for a in f.gltf.get("accessors", []))),
    Feature("no camera in the file", "framed by --camera auto",
            lambda f: not f.gltf.get("cameras")),
]



# -- the loader's conventions, reached by the closed-form (Rosetta) scenes -----------------------
# Read from the glTF JSON: what matters is what the file leaves to the loader to decide. Each
# row's check names the judge (oracle/verdicts/loader/checks.py, oracle/verdicts/loader/rosetta.py).


def _texture_infos(f: SceneFacts) -> list[dict[str, Any]]:
    infos = []
    for m in f.gltf.get("materials", []):
        pbr = m.get("pbrMetallicRoughness", {})
        for info in (pbr.get("baseColorTexture"), pbr.get("metallicRoughnessTexture"),
                     m.get("normalTexture"), m.get("emissiveTexture")):
            if isinstance(info, dict):
                infos.append(info)
    return infos


def _transforms(f: SceneFacts) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    return [(i, i["extensions"]["KHR_texture_transform"]) for i in _texture_infos(f)
            if "KHR_texture_transform" in i.get("extensions", {})]


def _transform_kind(offset: bool, rotation: bool, scale: bool) -> Callable[[SceneFacts], bool]:
    def detect(f: SceneFacts) -> bool:
        for _, t in _transforms(f):
            has = (any(v != 0 for v in t.get("offset", [0, 0])), t.get("rotation", 0) != 0,
                   len(set(t.get("scale", [1, 1]))) > 1)  # anisotropic scale
            if has == (offset, rotation, scale):
                return True
        return False
    return detect


def _texcoord_override(f: SceneFacts) -> bool:
    return any("texCoord" in t and t["texCoord"] != info.get("texCoord", 0)
               for info, t in _transforms(f))


def _materials_where(test: Callable[[dict[str, Any]], bool]) -> Callable[[SceneFacts], bool]:
    return lambda f: any(test(m) for m in f.gltf.get("materials", []))


def _mask_at_default(f: SceneFacts) -> bool:
    return any(m.get("alphaMode") == "MASK" and "alphaCutoff" not in m
               and m.get("pbrMetallicRoughness", {}).get("baseColorFactor", [1] * 4)[3] == 0.5
               for m in f.gltf.get("materials", []))


def _single_sided_back(f: SceneFacts) -> bool:
    ids = f.probe.back["camera"]
    return any("doubleSided" not in f.gltf_material(f.material_of(i)) for i in ids)


def _nodes(f: SceneFacts) -> list[dict[str, Any]]:
    return f.gltf.get("nodes", [])


def _rotated_nonuniform(f: SceneFacts) -> bool:
    return any("mesh" in n and n.get("rotation", [0, 0, 0, 1])[:3] != [0, 0, 0]
               and len(set(n.get("scale", [1, 1, 1]))) > 1 for n in _nodes(f))


def _child_of_rotated(f: SceneFacts) -> bool:
    nodes = _nodes(f)
    return any(n.get("rotation", [0, 0, 0, 1])[:3] != [0, 0, 0]
               and any("mesh" in nodes[c] for c in n.get("children", [])) for n in nodes)


def _normalized(component: int) -> Callable[[SceneFacts], bool]:
    return lambda f: any(a.get("normalized") and a.get("componentType") == component
                         for a in f.gltf.get("accessors", []))


def _wide_camera(f: SceneFacts) -> bool:
    return f.scene.camera is not None and f.manifest.width != f.manifest.height


CONVENTIONS: list[Feature] = [
    Feature("transform offset alone", "KHR_texture_transform with only an offset",
            _transform_kind(True, False, False), ("check:transform_matrices",)),
    Feature("transform rotation alone", "KHR_texture_transform with only a rotation (its sign)",
            _transform_kind(False, True, False), ("check:transform_matrices",)),
    Feature("transform anisotropic scale alone", "KHR_texture_transform with only a scale "
            "sx != sy", _transform_kind(False, False, True), ("check:transform_matrices",)),
    Feature("transform all, anisotropic", "offset, rotation and anisotropic scale together "
            "(T R S, not T S R)", _transform_kind(True, True, True),
            ("check:transform_matrices",)),
    Feature("transform texCoord override", "the extension's texCoord differs from the "
            "textureInfo's", _texcoord_override, ("check:texcoord_override",)),
    Feature("emissive strength", "KHR_materials_emissive_strength != 1",
            _materials_where(lambda m: "KHR_materials_emissive_strength"
                             in m.get("extensions", {})), ("check:emissive_strength",)),
    Feature("emissive texture (sRGB)", "an emissiveTexture, decoded as sRGB",
            _materials_where(lambda m: "emissiveTexture" in m), ("check:srgb_slots",)),
    Feature("alphaCutoff default", "a MASK material without alphaCutoff",
            _materials_where(lambda m: m.get("alphaMode") == "MASK" and "alphaCutoff" not in m),
            ("check:material_defaults",)),
    Feature("alpha at the cutoff", "a MASK material whose alpha equals the default cutoff 0.5",
            _mask_at_default, ("check:material_defaults",)),
    Feature("doubleSided default, back seen", "a material without doubleSided whose back face "
            "the camera sees", _single_sided_back, ("check:material_defaults",)),
    Feature("TRS, rotated non-uniform scale", "a mesh node with rotation and non-uniform scale",
            _rotated_nonuniform, ("check:node_transforms",)),
    Feature("node matrix", "a mesh node with a (column-major) matrix",
            lambda f: any("mesh" in n and "matrix" in n for n in _nodes(f)),
            ("check:node_transforms",)),
    Feature("child of a rotated parent", "a mesh node under a rotated node (parent x child)",
            _child_of_rotated, ("check:node_transforms",)),
    Feature("normalized u8", "a normalized unsigned byte accessor", _normalized(5121),
            ("check:normalized_ints",)),
    Feature("sparse substitution", "an accessor with sparse substitutions",
            lambda f: any("sparse" in a for a in f.gltf.get("accessors", [])),
            ("check:sparse_substitution",)),
    Feature("camera yfov, aspect != 1", "a perspective camera over a non-square image (yfov "
            "vertical, radians)", _wide_camera, ("check:camera_yfov",)),
]


def closed_form_manifests(folder: Path) -> list[Path]:
    """The manifests in ``folder`` whose ``tests`` name ``closed_form`` (the Rosetta
    convention scenes, judged against closed forms rather than against Mitsuba)."""
    return [p for p in sorted(Path(folder).glob("*.json"))
            if "closed_form" in json.loads(p.read_text(encoding="utf-8")).get("tests", [])]


# -- the table ------------------------------------------------------------------------------------


def table(facts: Iterable[SceneFacts],
          features: Sequence[Feature] = SCENE_DATA_FEATURES) -> dict[str, list[str]]:
    """feature name -> the scenes that reach it (in the order given)."""
    facts = list(facts)
    return {ft.name: [f.name for f in facts if ft.detect(f)] for ft in features}


def uncovered(rows: dict[str, list[str]],
              features: Sequence[Feature] = SCENE_DATA_FEATURES) -> list[str]:
    """Features without a scene that are not declared gaps: what CI fails on."""
    return [ft.name for ft in features if not rows[ft.name] and not ft.gap]


_INTRO = ("# Coverage of the validate corpus", "Generated by `vpt coverage --markdown "
          "docs/coverage.md` from the scene manifests whose `tests` include `validate`; do not "
          "edit. Detectors: `scenes/coverage.py`; ray reachability from the coarse geometric "
          "probe of `scenes/probe.py`.")
CONVENTIONS_INTRO = ("## The loader's conventions in the closed-form scenes", "The scenes "
                     "whose `tests` include `closed_form` (the Rosetta convention scenes, "
                     "judged against closed forms, not Mitsuba: "
                     "oracle/verdicts/loader/rosetta.py); "
                     "each row's check in oracle/verdicts/loader/checks.py.")


def _judged_by(ft: Feature) -> str:
    checks = [c.removeprefix("check:") for c in ft.covers if c.startswith("check:")]
    return f" (judged by `{'`, `'.join(checks)}` and the scene's Rosetta render)" if checks else ""


def markdown(rows: dict[str, list[str]], scenes: Sequence[str],
             features: Sequence[Feature] = SCENE_DATA_FEATURES,
             intro: tuple[str, str] = _INTRO) -> str:
    short = {s: f"s{k}" for k, s in enumerate(scenes)}
    lines = [intro[0], "", intro[1], "",
             "Scenes: " + ", ".join(f"{short[s]} = `{s}`" for s in scenes), "",
             "| feature | " + " | ".join(short[s] for s in scenes) + " | scenes |",
             "|---|" + "---|" * len(scenes) + "---|"]
    for ft in features:
        hit = rows[ft.name]
        marks = " | ".join("x" if s in hit else "" for s in scenes)
        count = str(len(hit)) if hit else ("GAP" if ft.gap else "**NONE**")
        lines.append(f"| {ft.name} | {marks} | {count} |")
    gaps = [ft for ft in features if ft.gap]
    if gaps:
        lines += ["", "Known gaps (no validate scene can reach them):", ""]
        lines += [f"- {ft.name}: {ft.gap}" for ft in gaps]
    lines += ["", "Features:", ""]
    lines += [f"- **{ft.name}**: {ft.description}" + _judged_by(ft) for ft in features]
    return "\n".join(lines) + "\n"


def report(facts: Sequence[SceneFacts], closed: Sequence[SceneFacts],
           features: Sequence[Feature] = SCENE_DATA_FEATURES
           ) -> tuple[str, dict[str, list[str]], dict[str, list[str]], list[str]]:
    """The whole `vpt coverage` page: the validate corpus's ``features`` (the caller may add
    rows this package cannot detect), then the loader's conventions in the closed-form scenes;
    with both tables and every uncovered row."""
    rows, convention_rows = table(facts, features), table(closed, CONVENTIONS)
    text = (markdown(rows, [f.name for f in facts], features) + "\n"
            + markdown(convention_rows, [f.name for f in closed], CONVENTIONS,
                       CONVENTIONS_INTRO))
    return text, rows, convention_rows, (uncovered(rows, features)
                                         + uncovered(convention_rows, CONVENTIONS))
