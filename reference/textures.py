"""Texture arrays for the exporter: sRGB decoding, wrap modes, and the baked images it needs."""

from __future__ import annotations

import numpy as np

from scenes.errors import InputError
from scenes.model import AlphaMode, Material, Scene, Texture, TextureRef

# glTF / OpenGL sampler enums -> Mitsuba bitmap wrap_mode
WRAP_MODES = {10497: "repeat", 33071: "clamp", 33648: "mirror"}


def srgb_to_linear(u8: np.ndarray) -> np.ndarray:
    """Exact sRGB EOTF of 8-bit values, in float64."""
    # The Mitsuba side's decode (it imports nothing of the Vulkan side, whose upload has its own
    # table: vulkan_pt.gpu_scene.srgb_texels_to_linear); the Rosetta answer key writes out the
    # specification's formula on [0, 1] values (oracle.verdicts.loader.closed_forms.srgb_eotf).
    c = np.asarray(u8, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def texture(scene: Scene, ref: TextureRef, what: str) -> Texture:
    if ref.texcoord not in (0, 1):
        raise InputError(scene.source, f"{what}: TEXCOORD_{ref.texcoord} unsupported (0 or 1)")
    if not 0 <= ref.index < len(scene.textures):
        raise InputError(scene.source, f"{what}: texture {ref.index} out of range")
    tex = scene.textures[ref.index]
    px = tex.pixels
    if px.dtype != np.uint8 or px.ndim != 3 or px.shape[2] != 4 or min(px.shape[:2]) < 1:
        raise InputError(tex.source or scene.source, f"{what}: expected (H, W, 4) uint8 pixels")
    return tex


def wrap_mode(scene: Scene, tex: Texture, what: str) -> str:
    """Mitsuba has one wrap mode per texture: glTF samplers with two different ones are refused."""
    if tex.wrap_s not in WRAP_MODES or tex.wrap_t not in WRAP_MODES:
        raise InputError(tex.source or scene.source, f"{what}: unknown wrap mode")
    if tex.wrap_s != tex.wrap_t:
        raise InputError(
            tex.source or scene.source,
            f"{what}: wrapS {tex.wrap_s} != wrapT {tex.wrap_t} (Mitsuba has one wrap mode)",
        )
    return WRAP_MODES[tex.wrap_s]


def constant_alpha(scene: Scene, mat: Material) -> float | None:
    """The material's alpha if it is the same everywhere, else None."""
    alpha = float(mat.base_color[3])
    if mat.base_color_texture is None:
        return alpha
    a = texture(scene, mat.base_color_texture, f"material {mat.name!r} baseColor").pixels[..., 3]
    if np.all(a == a.flat[0]):
        return alpha * float(a.flat[0]) / 255.0
    return None


def opacity_of_constant(mat: Material, alpha: float) -> float:
    if mat.alpha_mode == AlphaMode.MASK:
        return 1.0 if alpha >= mat.alpha_cutoff else 0.0
    if mat.alpha_mode == AlphaMode.BLEND:
        return min(max(alpha, 0.0), 1.0)
    return 1.0


def emission(scene: Scene, mat: Material) -> tuple[np.ndarray | None, tuple[float, float, float]]:
    """(baked image or None, constant radiance): emissive factor x decoded sRGB texture x opacity.

    Alpha scales emission (a BLEND surface exists, and so emits, with probability alpha); only a
    constant alpha can be folded into Mitsuba's area emitter, so varying alpha is refused.
    """
    scale = 1.0
    if mat.alpha_mode != AlphaMode.OPAQUE:
        alpha = constant_alpha(scene, mat)
        if alpha is None:
            raise InputError(
                scene.source,
                f"material {mat.name!r}: emissive with a varying alpha texture is unsupported",
            )
        scale = opacity_of_constant(mat, alpha)
    factor = tuple(float(e) * scale for e in mat.emissive)
    if mat.emissive_texture is None:
        return None, factor  # type: ignore[return-value]
    tex = texture(scene, mat.emissive_texture, f"material {mat.name!r} emissive")
    image = srgb_to_linear(tex.pixels[..., :3]) * np.asarray(factor)
    return image.astype(np.float32), factor  # type: ignore[return-value]
