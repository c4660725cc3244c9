"""Packs the scene model into the flat arrays the C++ GpuScene takes.

The layouts are defined once, in ``shaders/include/host_device.h``; the dtypes here mirror them
and every packing checks them against the sizes and offsets the extension reports
(``_core.layouts()``), so a drift between numpy and C++ fails loudly instead of shading garbage.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from scenes.model import IDENTITY_UV, AlphaMode, EnvMap, Material, Mesh, Scene, Texture

# what pack_vertices writes: position 3, normal 3, uv0 2, tangent 4, uv1 2, colour 4
VERTEX_FLOATS = 18
# Material texture slots, in host_device.h's TEX_SLOT_* order: (model field, dtype prefix).
TEXTURE_SLOTS = (("base_color_texture", "base_color"),
                 ("metallic_roughness_texture", "metallic_roughness"),
                 ("normal_texture", "normal"), ("emissive_texture", "emissive"))
LUMINANCE = np.array([0.212671, 0.715160, 0.072169])

MATERIAL_DTYPE = np.dtype(
    [
        ("base_color", "<f4", 4),
        ("emissive", "<f4", 3),
        ("metallic", "<f4"),
        ("roughness", "<f4"),
        ("normal_scale", "<f4"),
        ("alpha_cutoff", "<f4"),
        ("alpha_mode", "<u4"),
        ("base_color_tex", "<i4"),
        ("metallic_roughness_tex", "<i4"),
        ("normal_tex", "<i4"),
        ("emissive_tex", "<i4"),
        ("double_sided", "<u4"),
        ("texcoord_sets", "<u4"),
        ("pad1", "<u4"),
        ("pad2", "<u4"),
        *((f"{prefix}_uv_{row}", "<f4", 4) for _, prefix in TEXTURE_SLOTS for row in "uv"),
    ]
)
LIGHT_DTYPE = np.dtype([("direction", "<f4", 4), ("irradiance", "<f4", 4)])  # DirectionalLight


class LayoutError(RuntimeError):
    """The numpy packing disagrees with host_device.h as the C++ extension was built."""


def _core():
    from vulkan_pt import _core  # the compiled host; imported only when packing

    return _core


@cache
def device_constants() -> dict[str, int]:
    """VERTEX_FLOATS, ALPHA_MODE_* and PASS_FLAG_* of host_device.h."""
    return dict(_core().constants())


@cache
def check_layout(struct: str, dtype: np.dtype) -> None:
    """Raises LayoutError unless ``dtype`` has the size and the field offsets of ``struct``."""
    layout = _core().layouts()[struct]
    ours = {name: dtype.fields[name][1] for name in dtype.names}
    if dtype.itemsize != layout["size"] or ours != layout["fields"]:
        raise LayoutError(
            f"{struct}: numpy packs {dtype.itemsize} bytes with offsets {ours}, the extension "
            f"expects {layout['size']} bytes with offsets {layout['fields']}")


@cache
def check_alpha_modes() -> None:
    c = device_constants()
    ours = {f"ALPHA_MODE_{m.name}": int(m) for m in AlphaMode}
    theirs = {k: v for k, v in c.items() if k.startswith("ALPHA_MODE_")}
    if ours != theirs:
        raise LayoutError(f"alpha modes: scenes.model has {ours}, host_device.h {theirs}")


def _tex(ref) -> int:
    return -1 if ref is None else int(ref.index)


def pack_materials(materials: list[Material]) -> bytes:
    check_layout("Material", MATERIAL_DTYPE)
    check_alpha_modes()
    out = np.zeros(max(1, len(materials)), dtype=MATERIAL_DTYPE)
    for i, m in enumerate(materials):
        out[i]["base_color"] = m.base_color
        out[i]["emissive"] = m.emissive
        out[i]["metallic"] = m.metallic
        out[i]["roughness"] = m.roughness
        out[i]["normal_scale"] = m.normal_scale
        out[i]["alpha_cutoff"] = m.alpha_cutoff
        out[i]["alpha_mode"] = int(m.alpha_mode)
        out[i]["base_color_tex"] = _tex(m.base_color_texture)
        out[i]["metallic_roughness_tex"] = _tex(m.metallic_roughness_texture)
        out[i]["normal_tex"] = _tex(m.normal_texture)
        out[i]["emissive_tex"] = _tex(m.emissive_texture)
        out[i]["double_sided"] = int(m.double_sided)
        sets = 0
        for slot, (field, prefix) in enumerate(TEXTURE_SLOTS):
            ref = getattr(m, field)
            t = ref.transform if ref is not None else IDENTITY_UV
            out[i][f"{prefix}_uv_u"][:3] = t[:3]
            out[i][f"{prefix}_uv_v"][:3] = t[3:]
            if ref is not None and ref.texcoord == 1:
                sets |= 1 << slot
        out[i]["texcoord_sets"] = sets
    return out.tobytes()


def pack_vertices(mesh: Mesh) -> np.ndarray:
    """(n, VERTEX_FLOATS) float32: position 3, normal 3, uv0 2, tangent 4, uv1 2, colour 4."""
    n = len(mesh.positions)
    if device_constants()["VERTEX_FLOATS"] != VERTEX_FLOATS:
        raise LayoutError(f"host_device.h has VERTEX_FLOATS = "
                          f"{device_constants()['VERTEX_FLOATS']}; pack_vertices writes "
                          f"{VERTEX_FLOATS}")
    out = np.zeros((n, VERTEX_FLOATS), dtype=np.float32)
    out[:, 0:3] = mesh.positions
    if mesh.normals is None:
        raise ValueError(f"mesh {mesh.name!r} has no normals (the loader computes them)")
    out[:, 3:6] = mesh.normals
    if mesh.texcoords is not None:
        out[:, 6:8] = mesh.texcoords
    if mesh.tangents is not None:
        out[:, 8:12] = mesh.tangents
    else:
        out[:, 8:12] = (1.0, 0.0, 0.0, 1.0)  # never read: only normal-mapped meshes use them
    if mesh.texcoords1 is not None:
        out[:, 12:14] = mesh.texcoords1
    out[:, 14:18] = mesh.colors if mesh.colors is not None else 1.0
    return out


def instance_matrix_3x4(to_world: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(to_world, dtype=np.float64)[:3, :4], dtype=np.float32)


def mesh_is_opaque(scene: Scene, mesh: Mesh) -> bool:
    return scene.materials[mesh.material].alpha_mode == AlphaMode.OPAQUE


def pack_lights(scene: Scene) -> np.ndarray:
    """DirectionalLight records as one flat float32 array."""
    check_layout("DirectionalLight", LIGHT_DTYPE)
    out = np.zeros(len(scene.lights), dtype=LIGHT_DTYPE)
    for i, light in enumerate(scene.lights):
        out[i]["direction"][:3] = light.direction
        out[i]["irradiance"][:3] = light.irradiance
    return out.view(np.float32).reshape(-1)


def env_sampling_weights(env: EnvMap) -> np.ndarray:
    """Alias-table weights of the sampling cells (cell (x, y) = [x/W, (x+1)/W) x [y/H, (y+1)/H)
    in (u, v)): the largest luminance among the texels the bilinear lookup reads inside the cell
    (columns x-1..x+1, periodic; rows y-1..y+1, clamped: a superset of the footprint of Mitsuba's
    filter), times sin(theta at the cell's centre).

    The max keeps every direction with radiance at a light pdf > 0: with the texel's own
    luminance, a small sun's bilinear halo fell into dark cells, where BSDF-sampled hits carry
    MIS weight ~1 and became fireflies (measured on env_glossy: replicate maxima 43x the median,
    and per-pixel errors 10x larger than with this rule)."""
    # C++ (alias_table.cpp), two streaming passes: numpy's rolls and pads took 5 s at 8k x 4k.
    pixels = np.ascontiguousarray(env.pixels, dtype=np.float32)
    return _core().env_sampling_weights(pixels, np.ascontiguousarray(LUMINANCE, dtype=np.float64))


def srgb_texels_to_linear(rgba8: np.ndarray) -> np.ndarray:
    """(H, W, 4) uint8 sRGB-encoded colour (alpha linear) -> float32 linear, by the exact sRGB
    EOTF (IEC 61966-2-1), evaluated in float64 once per byte value."""
    c = np.arange(256, dtype=np.float64) / 255.0
    table = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)
    px = np.asarray(rgba8, dtype=np.uint8)
    out = np.empty(px.shape, dtype=np.float32)
    out[..., :3] = table[px[..., :3]]
    out[..., 3] = px[..., 3].astype(np.float32) / 255.0
    return np.ascontiguousarray(out)


def upload_texture(device_scene, tex: Texture) -> int:
    """Colour textures (sRGB) go up decoded on the host, in float32: lavapipe's sRGB formats
    decode up to 0.34 % off (byte 128: 0.2166 for 0.21586), which `vpt validate` measured on a
    directly seen textured emitter. Linear textures go up as 8-bit UNORM (exact: x / 255)."""
    if tex.srgb:
        return device_scene.add_texture_f32(srgb_texels_to_linear(tex.pixels), tex.wrap_s,
                                            tex.wrap_t)
    return device_scene.add_texture(np.ascontiguousarray(tex.pixels, dtype=np.uint8), False,
                                    tex.wrap_s, tex.wrap_t)
