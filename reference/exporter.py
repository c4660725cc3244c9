"""Scene model -> Mitsuba 3: a ``mi.load_dict`` dict (with the gltf_pbr plugin) or an XML file.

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
import os
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from reference import gltf_bsdf, two_sided_area
from reference.geometry import WorldMesh, world_mesh
from reference.mitsuba_env import init_mitsuba
from reference.ply import write_ply
from reference.textures import (
    constant_alpha,
    emission,
    opacity_of_constant,
    srgb_to_linear,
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


def _emitter_dict(scene: Scene, mat: Material, wm: WorldMesh | None = None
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
        em = _emitter_dict(scene, scene.materials[wm.material], wm)
        emitter = mi.load_dict(em) if em is not None else None
        out[f"shape_{k}"] = _mitsuba_mesh(wm, bsdfs[wm.material], emitter,
                                          wm.material in colored)
    return out


# ---------------------------------------------------------------------- XML for stock Mitsuba

XML_NOTE = """
Exported from the vpt scene model for STOCK Mitsuba 3 (no Python plugins). Not the reference:
the reference renders use the gltf_pbr plugin via export_dict. Approximations here:
- glTF metal-roughness -> `principled` (GGX, alpha = roughness^2, specular 0.5 i.e. F0 = 0.04,
  metallic, base colour): Disney diffuse and separable Smith G instead of glTF Lambert x (1 - F)
  and the height-correlated V. double-sided -> `twosided`.
- normal maps -> `normalmap` (Mitsuba's own tangent frame and shadowing, not the contract's
  ensure_normal_consistency rule).
- alpha -> `mask`: BLEND opacity = alpha (exact); MASK opacity = alpha >= cutoff per texel
  (the contract thresholds after bilinear filtering; exact for constant alpha).
- emissive meshes carry no vertex normals (Mitsuba's area emitter is one-sided about the
  shading normal; the contract's is about the geometric one), so they shade flat.
- double-sided emissive materials -> one-sided `area` (stock Mitsuba has no two-sided
  emitter): their back faces are black here, where the contract has them emit too.
- COLOR_0, TEXCOORD_1 and KHR_texture_transform are not exported (stock `bitmap` reads uv with
  no transform and `principled` has no vertex colours); `vpt export` warns when a scene has them.
Exact where the scene does not depend on the BRDF: camera, film, env, lights, emission of
single-sided materials, alpha of constant value, geometry and winding.
"""


def xml_unsupported(scene: Scene, meshes: list[WorldMesh]) -> list[str]:
    """What the scene has that stock-Mitsuba XML cannot say (see XML_NOTE)."""
    refs = [r for m in used_materials(scene) for r in texture_refs(scene.materials[m]).values()]
    lacking = []
    if colored_materials(meshes):
        lacking.append("COLOR_0 vertex colours")
    if any(r.texcoord == 1 for r in refs):
        lacking.append("TEXCOORD_1 (textures read TEXCOORD_0)")
    if any(tuple(r.transform) != IDENTITY_UV for r in refs):
        lacking.append("KHR_texture_transform")
    return lacking


def _xml_value(parent: ET.Element, tag: str, name: str, value: Any) -> ET.Element:
    return ET.SubElement(parent, tag, name=name, value=str(value))


def _xml_matrix(parent: ET.Element, name: str, m: np.ndarray) -> None:
    t = ET.SubElement(parent, "transform", name=name)
    ET.SubElement(t, "matrix", value=" ".join(repr(float(v)) for v in np.asarray(m).reshape(-1)))


def _xml_rgb(parent: ET.Element, name: str, value) -> None:
    ET.SubElement(parent, "rgb", name=name, value=", ".join(repr(float(v)) for v in value))


def _write_bitmap(path: Path, array: np.ndarray) -> None:
    import mitsuba as mi

    path.parent.mkdir(parents=True, exist_ok=True)
    mi.Bitmap(np.ascontiguousarray(array, dtype=np.float32)).write(str(path))


def _xml_texture(parent, name: str, out_dir: Path, rel: str, array, wrap: str) -> None:
    """A linear float EXR texture (factors and sRGB decoding baked in), raw, bilinear."""
    _write_bitmap(out_dir / rel, array)
    t = ET.SubElement(parent, "texture", type="bitmap", name=name)
    _xml_value(t, "string", "filename", rel)
    _xml_value(t, "boolean", "raw", "true")
    _xml_value(t, "string", "filter_type", "bilinear")
    _xml_value(t, "string", "wrap_mode", wrap)


def _xml_material(root: ET.Element, scene: Scene, m: int, out_dir: Path) -> str:
    mat = scene.materials[m]
    label = f"material {mat.name!r}"
    bsdf_id = f"mat{m}"
    principled = ET.Element("bsdf", type="principled")
    if mat.base_color_texture is not None:
        tex = texture(scene, mat.base_color_texture, f"{label} baseColor")
        image = srgb_to_linear(tex.pixels[..., :3]) * np.asarray(mat.base_color[:3])
        wrap = wrap_mode(scene, tex, f"{label} baseColor")
        _xml_texture(principled, "base_color", out_dir, f"textures/{bsdf_id}_base.exr", image, wrap)
    else:
        _xml_rgb(principled, "base_color", mat.base_color[:3])
    if mat.metallic_roughness_texture is not None:
        tex = texture(scene, mat.metallic_roughness_texture, f"{label} metallicRoughness")
        wrap = wrap_mode(scene, tex, f"{label} metallicRoughness")
        px = tex.pixels.astype(np.float64) / 255.0
        channels = (("metallic", 2, mat.metallic), ("roughness", 1, mat.roughness))
        for name, channel, factor in channels:
            image = px[..., channel : channel + 1] * factor
            _xml_texture(principled, name, out_dir, f"textures/{bsdf_id}_{name}.exr", image, wrap)
    else:
        _xml_value(principled, "float", "metallic", float(mat.metallic))
        _xml_value(principled, "float", "roughness", float(mat.roughness))
    _xml_value(principled, "float", "specular", 0.5)

    bsdf = principled
    if mat.normal_texture is not None:
        tex = texture(scene, mat.normal_texture, f"{label} normal")
        wrap = wrap_mode(scene, tex, f"{label} normal")
        wrapper = ET.Element("bsdf", type="normalmap")
        image = tex.pixels[..., :3].astype(np.float64) / 255.0
        _xml_texture(wrapper, "normalmap", out_dir, f"textures/{bsdf_id}_normal.exr", image, wrap)
        wrapper.append(bsdf)
        bsdf = wrapper
    if mat.double_sided:
        wrapper = ET.Element("bsdf", type="twosided")
        wrapper.append(bsdf)
        bsdf = wrapper
    if mat.alpha_mode != AlphaMode.OPAQUE:
        wrapper = ET.Element("bsdf", type="mask")
        alpha = constant_alpha(scene, mat)
        if alpha is not None:
            _xml_value(wrapper, "float", "opacity", repr(opacity_of_constant(mat, alpha)))
        else:
            tex = texture(scene, mat.base_color_texture, f"{label} baseColor")
            image = tex.pixels[..., 3:4].astype(np.float64) / 255.0 * float(mat.base_color[3])
            if mat.alpha_mode == AlphaMode.MASK:  # per texel: see XML_NOTE
                image = (image >= mat.alpha_cutoff).astype(np.float64)
            wrap = wrap_mode(scene, tex, f"{label} baseColor")
            rel = f"textures/{bsdf_id}_opacity.exr"
            _xml_texture(wrapper, "opacity", out_dir, rel, image, wrap)
        wrapper.append(bsdf)
        bsdf = wrapper
    bsdf.set("id", bsdf_id)
    root.append(bsdf)
    return bsdf_id


def export_xml(scene: Scene, settings: RenderSettings, out_dir: Path) -> Path:
    """Write ``scene.xml`` (stock plugins only), PLY meshes and EXR textures into ``out_dir``."""
    init_mitsuba()
    check_scene(scene, settings)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    root = ET.Element("scene", version="3.0.0")
    root.append(ET.Comment(XML_NOTE))

    integ = ET.SubElement(root, "integrator", type=integrator_type(scene))
    ET.SubElement(integ, "integer", name="max_depth", value=str(settings.max_depth))
    ET.SubElement(integ, "integer", name="rr_depth", value=str(settings.rr_depth))
    _xml_value(integ, "boolean", "hide_emitters", "false")

    sensor = ET.SubElement(root, "sensor", type="perspective")
    _xml_value(sensor, "float", "fov", repr(math.degrees(float(scene.camera.yfov))))
    _xml_value(sensor, "string", "fov_axis", "y")
    _xml_value(sensor, "float", "near_clip", repr(float(scene.camera.znear)))
    _xml_value(sensor, "float", "far_clip", repr(FAR_CLIP))
    _xml_matrix(sensor, "to_world", camera_matrix(scene))
    sampler = ET.SubElement(sensor, "sampler", type="independent")
    _xml_value(sampler, "integer", "sample_count", settings.spp)
    _xml_value(sampler, "integer", "seed", settings.seed)
    film = ET.SubElement(sensor, "film", type="hdrfilm")
    _xml_value(film, "integer", "width", settings.width)
    _xml_value(film, "integer", "height", settings.height)
    _xml_value(film, "string", "pixel_format", "rgb")
    _xml_value(film, "string", "component_format", "float32")
    ET.SubElement(film, "rfilter", type="box")

    if env_exported(scene):
        _write_bitmap(out_dir / "env.exr", scene.env.pixels)
        env = ET.SubElement(root, "emitter", type="envmap")
        _xml_value(env, "string", "filename", "env.exr")
        _xml_value(env, "float", "scale", repr(float(scene.env.scale)))
        t = ET.SubElement(env, "transform", name="to_world")
        ET.SubElement(t, "rotate", y="1", angle=repr(float(scene.env.rotation_y_deg)))
    if settings.directional_on(scene):
        for light in scene.lights:
            e = ET.SubElement(root, "emitter", type="directional")
            d = [float(v) for v in light.direction]
            ET.SubElement(e, "vector", name="direction", x=repr(d[0]), y=repr(d[1]), z=repr(d[2]))
            _xml_rgb(e, "irradiance", light.irradiance)

    meshes = world_meshes(scene)
    lacking = xml_unsupported(scene, meshes)
    if lacking:
        warnings.warn(f"{scene.source}: the stock-Mitsuba XML leaves out {', '.join(lacking)} "
                      "(the reference renders through export_dict have them)", stacklevel=2)
    ids = {m: _xml_material(root, scene, m, out_dir) for m in used_materials(scene)}
    for k, wm in enumerate(meshes):
        mat = scene.materials[wm.material]
        emitter = _emitter_dict(scene, mat)
        rel = f"meshes/{k:04d}.ply"
        # see XML_NOTE: emissive meshes shade flat so the area emitter faces along ng
        normals = None if emitter is not None else wm.normals
        write_ply(out_dir / rel, wm.positions, wm.indices, normals, wm.texcoords)
        shape = ET.SubElement(root, "shape", type="ply", id=f"shape{k}")
        _xml_value(shape, "string", "filename", rel)
        _xml_value(shape, "boolean", "face_normals", "true" if normals is None else "false")
        ET.SubElement(shape, "ref", id=ids[wm.material])
        if emitter is not None:  # always one-sided: see XML_NOTE
            e = ET.SubElement(shape, "emitter", type="area")
            image, constant = emission(scene, mat)
            if image is None:
                _xml_rgb(e, "radiance", constant)
            else:
                tex = texture(scene, mat.emissive_texture, "emissive")
                wrap = wrap_mode(scene, tex, "emissive")
                _xml_texture(e, "radiance", out_dir, f"textures/emit{k:04d}.exr", image, wrap)

    ET.indent(root)
    path = out_dir / "scene.xml"
    # Written last and atomically: an interrupted export has no scene.xml, never a torn one.
    tmp = path.with_name(f".scene.xml.{os.getpid()}.tmp")
    try:
        ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
