"""Which renderer paths the scene corpus reaches: FEATURES, each detected from the data.

A detector sees one scene's ``SceneFacts``: the loaded model, its manifest, the glTF JSON (for
what the model folds away, e.g. emissive strength), the specialization constants the Vulkan pass
compiles for it (computed by the caller: this package does not import the renderer) and a
geometric probe of what camera, bounce and shadow rays hit (scenes/probe.py, coarse by design).

``covers`` ties features to what the loader and the pass accept (texture slots, alpha modes,
wrap modes, extensions, specialization constants): tests/test_coverage.py derives those lists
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

DEFAULT_BOUNCES = 8  # the manifest schema's default max_bounces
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
_PCG_GAP = ("vpt validate renders with the Sobol sampler only: neither ValidateOptions nor the "
            "manifest schema names a sampler (USE_PCG=1 is rendered by "
            "tests/vulkan_pt/test_render_smoke.py, not compared with Mitsuba)")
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


FEATURES: list[Feature] = [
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


# -- the table ------------------------------------------------------------------------------------


def table(facts: Iterable[SceneFacts],
          features: Sequence[Feature] = FEATURES) -> dict[str, list[str]]:
    """feature name -> the scenes that reach it (in the order given)."""
    facts = list(facts)
    return {ft.name: [f.name for f in facts if ft.detect(f)] for ft in features}


def uncovered(rows: dict[str, list[str]], features: Sequence[Feature] = FEATURES) -> list[str]:
    """Features without a scene that are not declared gaps: what CI fails on."""
    return [ft.name for ft in features if not rows[ft.name] and not ft.gap]


def markdown(rows: dict[str, list[str]], scenes: Sequence[str],
             features: Sequence[Feature] = FEATURES) -> str:
    short = {s: f"s{k}" for k, s in enumerate(scenes)}
    lines = ["# Coverage of the validate corpus", "",
             "Generated by `vpt coverage --markdown docs/coverage.md` from the scene manifests "
             "whose `tests` include `validate`; do not edit. Detectors: `scenes/coverage.py`; "
             "ray reachability from the coarse geometric probe of `scenes/probe.py`.", "",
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
    lines += [f"- **{ft.name}**: {ft.description}" for ft in features]
    return "\n".join(lines) + "\n"
