"""Scene model -> an XML file for STOCK Mitsuba 3 (`vpt export`): an approximation of the
reference for people without the project's plugins, never what the verdicts render (they use
reference/exporter.py's ``export_dict``). XML_NOTE states every approximation.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from reference.exporter import (
    FAR_CLIP,
    camera_matrix,
    check_scene,
    colored_materials,
    emitter_dict,
    env_exported,
    integrator_type,
    texture_refs,
    used_materials,
    world_meshes,
)
from reference.geometry import WorldMesh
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
from scenes.model import IDENTITY_UV, AlphaMode, Scene
from scenes.settings import RenderSettings
from vpt_common.atomic_write import atomic_file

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
        emitter = emitter_dict(scene, mat)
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
    with atomic_file(path) as tmp:
        ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    return path
