"""Scene model -> Mitsuba 3: the reference's ``mi.load_dict`` dict (with the gltf_pbr plugin),
and the plain values both it and the stock-Mitsuba XML approximation (reference/xml_export.py)
are made of.

The mapping (docs/conventions.md is the contract; each choice is stated where it is made):
- camera: ``perspective``, ``to_world = camera_to_world @ diag(-1, 1, -1, 1)`` (Mitsuba's camera
  looks along +Z with +X to the left), ``fov = degrees(yfov)``, ``fov_axis = "y"``,
  ``near_clip = camera.znear``; ``hdrfilm`` rgb float32 with a one-pixel ``box`` filter;
- integrator: ``max_depth = max_bounces + 1``, ``rr_depth = max_depth + 1`` (no roulette),
  ``volpath`` when a used material has alpha (its shadow rays honour null transmission),
  otherwise ``path``;
- geometry: one world-space mesh per instance (reference/geometry.py: winding and frames);
  Mitsuba gets *no* vertex normals, so its shading frame and the one-sided ``area`` emitter
  follow the geometric normal (Mitsuba's area emitter tests the shading normal); the
  interpolated normals and tangents travel as mesh attributes read by the plugin;
- env: ``envmap`` from the float32 array, ``scale``, ``to_world = rotate(+Y, rotation_y_deg)``;
  an all-zero map is left out (it adds nothing);
- directional lights: ``directional`` with ``direction`` (propagation) and ``irradiance``, on
  per RenderSettings.directional_on;
- emission: emissive factor x decoded sRGB texture (baked), on the material's sides: ``area``
  (one-sided) for a single-sided material, ``two_sided_area`` (reference/two_sided_area.py)
  for a double-sided one, as glTF's ``doubleSided`` lights both faces;
- textures: ``bitmap``, bilinear, LOD 0, base colour sRGB (raw=False), alpha, metallic-
  roughness and normal maps raw, one wrap mode per texture; each texture's coordinate set
  (TEXCOORD_0 = Mitsuba's uv, TEXCOORD_1 = a mesh attribute) and KHR_texture_transform go to the
  plugin, which maps the uv before the lookup. Emissive textures must read TEXCOORD_0
  untransformed (Mitsuba's area emitter evaluates them at its own uv);
- COLOR_0: mesh attributes ``vertex_color`` (RGB) and ``vertex_color_alpha`` for every mesh of a
  material some coloured mesh uses (white where a mesh has none); the plugin multiplies base
  colour and alpha by them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from reference import gltf_bsdf, two_sided_area
from reference.geometry import WorldMesh, world_mesh
from reference.mitsuba_env import init_mitsuba
from reference.textures import (
    emission,
    texture,
    wrap_mode,
)
from scenes.errors import InputError
from scenes.model import IDENTITY_UV, AlphaMode, Material, Scene, TextureRef
from scenes.settings import RenderSettings

# Bump whenever the mapping changes: it is part of every reference cache key.
EXPORTER_VERSION = "4"
NORMAL_ATTR = gltf_bsdf.NORMAL_ATTR
# The Vulkan pass has no far plane (T_MAX = 1e30); Mitsuba needs one. 1e6 cut off the
# `vpt stress` scale_1e5 scene (camera 1.5e6 away); 1e20 is far beyond what float32 resolves.
FAR_CLIP = 1e20
GLTF_TO_MITSUBA_CAMERA = np.diag([-1.0, 1.0, -1.0, 1.0])


# ---------------------------------------------------------------------- shared, plain values


def check_scene(scene: Scene, settings: RenderSettings) -> None:
    settings.validate()
    for k, inst in enumerate(scene.instances):
        if not 0 <= inst.mesh < len(scene.meshes):
            raise InputError(scene.source, f"instance {k}: mesh {inst.mesh} out of range")
    for mesh in scene.meshes:
        if not 0 <= mesh.material < len(scene.materials):
            raise InputError(
                scene.source, f"mesh {mesh.name!r}: material {mesh.material} out of range"
            )
    if scene.camera is None:
        raise InputError(scene.source, "no camera")
    yfov = float(scene.camera.yfov)
    if not 0.0 < yfov < math.pi:
        raise InputError(scene.source, f"camera yfov {yfov} rad outside (0, pi)")
    m = np.asarray(scene.camera.to_world, dtype=np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise InputError(scene.source, "camera to_world is not a finite 4x4 matrix")
    if scene.env is not None:
        px = np.asarray(scene.env.pixels)
        where = scene.env.source or scene.source
        if px.ndim != 3 or px.shape[2] != 3 or min(px.shape[:2]) < 2:
            raise InputError(where, f"env map must be (H, W, 3) with H, W >= 2, got {px.shape}")
        if not np.all(np.isfinite(px)) or np.any(px < 0):
            raise InputError(where, "env map has non-finite or negative texels")
        if not (math.isfinite(scene.env.scale) and scene.env.scale >= 0):
            raise InputError(where, f"env scale {scene.env.scale} must be finite and >= 0")
    for light in scene.lights:
        d = np.asarray(light.direction, dtype=np.float64)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0:
            raise InputError(scene.source, "directional light with an invalid direction")


def camera_matrix(scene: Scene) -> np.ndarray:
    return np.asarray(scene.camera.to_world, dtype=np.float64) @ GLTF_TO_MITSUBA_CAMERA


def integrator_type(scene: Scene) -> str:
    return "volpath" if scene.has_alpha else "path"


def env_exported(scene: Scene) -> bool:
    return scene.env is not None and bool(np.any(np.asarray(scene.env.pixels) > 0))


def used_materials(scene: Scene) -> list[int]:
    return sorted({scene.meshes[i.mesh].material for i in scene.instances})


def texture_refs(mat: Material) -> dict[str, TextureRef]:
    """The material's textures by plugin slot name (emissive included)."""
    refs = {"base_color": mat.base_color_texture,
            "metallic_roughness": mat.metallic_roughness_texture,
            "normal": mat.normal_texture, "emissive": mat.emissive_texture}
    return {slot: ref for slot, ref in refs.items() if ref is not None}


def colored_materials(meshes: list[WorldMesh]) -> set[int]:
    """Materials some mesh with COLOR_0 uses: the plugin reads colour attributes for them."""
    return {wm.material for wm in meshes if wm.colors is not None}


def world_meshes(scene: Scene) -> list[WorldMesh]:
    meshes = [world_mesh(scene, k) for k in range(len(scene.instances))]
    for wm in meshes:
        mat = scene.materials[wm.material]
        sets = {ref.texcoord for ref in texture_refs(mat).values()}
        if 0 in sets and wm.texcoords is None:
            raise InputError(scene.source, f"{wm.name}: textured material but no TEXCOORD_0")
        if 1 in sets and wm.texcoords1 is None:
            raise InputError(scene.source, f"{wm.name}: a texture reads TEXCOORD_1, which the "
                                           "mesh does not have")
        if mat.normal_texture is not None and wm.tangents is None:
            raise InputError(
                scene.source,
                f"{wm.name}: normal map but no TANGENT attribute (tangent generation is not "
                "part of the contract, so neither renderer invents one)",
            )
    return meshes


# ---------------------------------------------------------------------- mi.load_dict


def _rgb(value) -> dict[str, Any]:
    return {"type": "rgb", "value": [float(v) for v in value]}


def _bitmap_texture(array: np.ndarray, raw: bool, wrap: str) -> dict[str, Any]:
    import mitsuba as mi

    return {
        "type": "bitmap",
        "bitmap": mi.Bitmap(np.ascontiguousarray(array)),
        "raw": raw,
        "filter_type": "bilinear",
        "wrap_mode": wrap,
    }


def _material_dict(scene: Scene, mat: Material, vertex_color: bool = False) -> dict[str, Any]:
    d: dict[str, Any] = {
        "vertex_color": vertex_color,
        "type": gltf_bsdf.PLUGIN_NAME,
        "base_color_r": float(mat.base_color[0]),
        "base_color_g": float(mat.base_color[1]),
        "base_color_b": float(mat.base_color[2]),
        "alpha": float(mat.base_color[3]),
        "metallic": float(mat.metallic),
        "roughness": float(mat.roughness),
        "normal_scale": float(mat.normal_scale),
        "alpha_mode": int(mat.alpha_mode),
        "alpha_cutoff": float(mat.alpha_cutoff),
        "double_sided": bool(mat.double_sided),
    }
    label = f"material {mat.name!r}"
    if mat.base_color_texture is not None:
        tex = texture(scene, mat.base_color_texture, f"{label} baseColor")
        wrap = wrap_mode(scene, tex, f"{label} baseColor")
        # 8-bit bitmaps are sRGB-tagged: raw=False decodes each texel before filtering
        d["base_color_texture"] = _bitmap_texture(tex.pixels[..., :3], raw=False, wrap=wrap)
        if mat.alpha_mode != AlphaMode.OPAQUE:
            d["alpha_texture"] = _bitmap_texture(tex.pixels[..., 3:4], raw=True, wrap=wrap)
    if mat.metallic_roughness_texture is not None:
        tex = texture(scene, mat.metallic_roughness_texture, f"{label} metallicRoughness")
        wrap = wrap_mode(scene, tex, f"{label} metallicRoughness")
        d["metallic_roughness_texture"] = _bitmap_texture(tex.pixels[..., :3], raw=True, wrap=wrap)
    if mat.normal_texture is not None:
        tex = texture(scene, mat.normal_texture, f"{label} normal")
        wrap = wrap_mode(scene, tex, f"{label} normal")
        d["normal_texture"] = _bitmap_texture(tex.pixels[..., :3], raw=True, wrap=wrap)
    for slot, ref in texture_refs(mat).items():
        if slot == "emissive":
            continue
        d[f"{slot}_texcoord"] = int(ref.texcoord)
        for k, value in enumerate(ref.transform):
            d[f"{slot}_uv_{k}"] = float(value)
    return d


def emitter_plugin(mat: Material) -> str:
    """The emitter of an emissive material: it emits on the sides the material shades."""
    return two_sided_area.PLUGIN_NAME if mat.double_sided else "area"


def emitter_dict(scene: Scene, mat: Material, wm: WorldMesh | None = None
                  ) -> dict[str, Any] | None:
    if not mat.is_emissive:
        return None
    ref = mat.emissive_texture
    if ref is not None and (ref.texcoord != 0 or tuple(ref.transform) != IDENTITY_UV):
        raise InputError(scene.source, f"material {mat.name!r}: an emissive texture on "
                         "TEXCOORD_1 or with KHR_texture_transform is unsupported by the "
                         "reference (Mitsuba's area emitter reads TEXCOORD_0 untransformed)")
    varying = wm is not None and wm.colors is not None and np.any(wm.colors[:, 3] != 1.0)
    if mat.alpha_mode != AlphaMode.OPAQUE and varying:
        raise InputError(scene.source, f"material {mat.name!r}: emissive with COLOR_0 alpha "
                         "is unsupported (alpha scales emission; the area emitter's is constant)")
    image, constant = emission(scene, mat)
    plugin = emitter_plugin(mat)
    if image is None:
        if max(constant) <= 0.0:
            return None
        return {"type": plugin, "radiance": _rgb(constant)}
    tex = texture(scene, mat.emissive_texture, f"material {mat.name!r} emissive")
    wrap = wrap_mode(scene, tex, f"material {mat.name!r} emissive")
    return {"type": plugin, "radiance": _bitmap_texture(image, raw=True, wrap=wrap)}


def _mitsuba_mesh(wm: WorldMesh, bsdf, emitter, vertex_color: bool = False):
    import drjit as dr
    import mitsuba as mi

    props = mi.Properties()
    props["bsdf"] = bsdf
    if emitter is not None:
        props["emitter"] = emitter
    has_uv = wm.texcoords is not None
    mesh = mi.Mesh(wm.name, len(wm.positions), len(wm.indices), props, False, has_uv)
    params = mi.traverse(mesh)
    params["vertex_positions"] = mi.Float(wm.positions.reshape(-1))
    params["faces"] = mi.UInt32(wm.indices.reshape(-1))
    if has_uv:
        params["vertex_texcoords"] = mi.Float(wm.texcoords.reshape(-1))
    params.update()
    mesh.add_attribute(NORMAL_ATTR, 3, mi.Float(wm.normals.reshape(-1)))
    if wm.tangents is not None:
        tangents = np.ascontiguousarray(wm.tangents[:, :3]).reshape(-1)
        mesh.add_attribute(gltf_bsdf.TANGENT_ATTR, 3, mi.Float(tangents))
        mesh.add_attribute(gltf_bsdf.TANGENT_SIGN_ATTR, 1, mi.Float(wm.tangents[:, 3].copy()))
    if vertex_color:
        colors = wm.colors if wm.colors is not None else np.ones((len(wm.positions), 4),
                                                                 np.float32)
        rgb = np.ascontiguousarray(colors[:, :3]).reshape(-1)
        mesh.add_attribute(gltf_bsdf.COLOR_ATTR, 3, mi.Float(rgb))
        mesh.add_attribute(gltf_bsdf.COLOR_ALPHA_ATTR, 1, mi.Float(colors[:, 3].copy()))
    if wm.texcoords1 is not None:
        uvw = np.zeros((len(wm.positions), 3), np.float32)
        uvw[:, :2] = wm.texcoords1
        mesh.add_attribute(gltf_bsdf.TEXCOORD1_ATTR, 3, mi.Float(uvw.reshape(-1)))
    dr.eval()
    return mesh


def _sensor_dict(scene: Scene, settings: RenderSettings) -> dict[str, Any]:
    import mitsuba as mi

    return {
        "type": "perspective",
        "fov": math.degrees(float(scene.camera.yfov)),
        "fov_axis": "y",
        "near_clip": float(scene.camera.znear),
        "far_clip": FAR_CLIP,
        "to_world": mi.ScalarTransform4f(camera_matrix(scene).tolist()),
        "sampler": {"type": "independent", "sample_count": settings.spp, "seed": settings.seed},
        "film": {
            "type": "hdrfilm",
            "width": settings.width,
            "height": settings.height,
            "pixel_format": "rgb",
            "component_format": "float32",
            "rfilter": {"type": "box"},
        },
    }


def export_dict(scene: Scene, settings: RenderSettings) -> dict[str, Any]:
    """A scene dict for ``mi.load_dict`` (live Mitsuba objects inside: load it once)."""
    init_mitsuba()
    gltf_bsdf.register()
    two_sided_area.register()
    import mitsuba as mi

    check_scene(scene, settings)
    out: dict[str, Any] = {
        "type": "scene",
        "integrator": {
            "type": integrator_type(scene),
            "max_depth": settings.max_depth,
            "rr_depth": settings.rr_depth,
            "hide_emitters": False,
        },
        "sensor": _sensor_dict(scene, settings),
    }
    if env_exported(scene):
        out["env"] = {
            "type": "envmap",
            "bitmap": mi.Bitmap(np.ascontiguousarray(scene.env.pixels, dtype=np.float32)),
            "scale": float(scene.env.scale),
            "to_world": mi.ScalarTransform4f().rotate([0, 1, 0], float(scene.env.rotation_y_deg)),
        }
    if settings.directional_on(scene):
        for k, light in enumerate(scene.lights):
            out[f"light_{k}"] = {
                "type": "directional",
                "direction": [float(v) for v in light.direction],
                "irradiance": _rgb(light.irradiance),
            }
    meshes = world_meshes(scene)
    colored = colored_materials(meshes)
    bsdfs = {
        m: mi.load_dict(_material_dict(scene, scene.materials[m], m in colored))
        for m in used_materials(scene)
    }
    for k, wm in enumerate(meshes):
        em = emitter_dict(scene, scene.materials[wm.material], wm)
        emitter = mi.load_dict(em) if em is not None else None
        out[f"shape_{k}"] = _mitsuba_mesh(wm, bsdfs[wm.material], emitter,
                                          wm.material in colored)
    return out
