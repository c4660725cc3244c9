"""Materials: metal-roughness factors and defaults, each texture slot's colour space, texture
set and KHR_texture_transform matrix, emissive strength, alpha mode and cutoff, sidedness."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from scenes.gltf.reader import GltfReader
from scenes.model import (
    IDENTITY_UV,
    AlphaMode,
    Material,
    TextureRef,
)

_ALPHA_MODES = {"OPAQUE": AlphaMode.OPAQUE, "MASK": AlphaMode.MASK, "BLEND": AlphaMode.BLEND}


class MaterialReader(GltfReader):
    """Materials and the texture reference of each slot."""

    def _material(self, index: Any, referrer: str) -> int:
        if index in self._materials:
            return self._materials[index]
        if index is None:
            material = Material()  # glTF default material: base 1, metallic 1, roughness 1
        else:
            material = self._load_material(index, referrer)
        self._materials[index] = len(self.scene.materials)
        self.scene.materials.append(material)
        return self._materials[index]

    def _load_material(self, index: int, referrer: str) -> Material:
        mat = self._item("materials", index, referrer)
        label = f"material {index} ({mat.get('name', 'unnamed')})"
        pbr = mat.get("pbrMetallicRoughness", {})
        base = self._factor(pbr.get("baseColorFactor", [1, 1, 1, 1]), 4, f"{label} baseColorFactor")
        metallic = self._factor([pbr.get("metallicFactor", 1.0)], 1, f"{label} metallicFactor")
        roughness = self._factor([pbr.get("roughnessFactor", 1.0)], 1, f"{label} roughnessFactor")
        emissive = self._factor(mat.get("emissiveFactor", [0, 0, 0]), 3, f"{label} emissiveFactor")
        strength_ext = mat.get("extensions", {}).get("KHR_materials_emissive_strength", {})
        strength = float(strength_ext.get("emissiveStrength", 1.0))
        if not math.isfinite(strength) or strength < 0.0:
            raise self._error(f"{label}: emissiveStrength {strength} must be finite and >= 0")
        alpha_name = mat.get("alphaMode", "OPAQUE")
        if alpha_name not in _ALPHA_MODES:
            raise self._error(f"{label}: unknown alphaMode {alpha_name!r}")
        cutoff = float(mat.get("alphaCutoff", 0.5))
        if not math.isfinite(cutoff) or cutoff < 0.0:
            raise self._error(f"{label}: alphaCutoff {cutoff} must be >= 0")
        if "occlusionTexture" in mat:
            # by design, not a loss: the path tracer computes occlusion itself (no --strict error)
            warnings.warn(f"{self.path}: {label}: occlusionTexture not applied (ambient occlusion "
                          "is what path tracing computes)", stacklevel=4)
        normal_info = mat.get("normalTexture")
        normal_scale = float(normal_info.get("scale", 1.0)) if normal_info else 1.0
        if not math.isfinite(normal_scale):
            raise self._error(f"{label}: non-finite normalTexture scale")
        return Material(
            name=mat.get("name") or f"material{index}",
            base_color=tuple(base),
            base_color_texture=self._texture_ref(pbr.get("baseColorTexture"), True, label),
            metallic=metallic[0],
            roughness=roughness[0],
            metallic_roughness_texture=self._texture_ref(
                pbr.get("metallicRoughnessTexture"), False, label
            ),
            normal_texture=self._texture_ref(normal_info, False, label),
            normal_scale=normal_scale,
            emissive=tuple(e * strength for e in emissive),
            emissive_texture=self._texture_ref(mat.get("emissiveTexture"), True, label),
            alpha_mode=_ALPHA_MODES[alpha_name],
            alpha_cutoff=cutoff,
            double_sided=bool(mat.get("doubleSided", False)),
        )

    def _factor(self, value: Any, n: int, what: str) -> list[float]:
        arr = self._vector(value, n, what)
        # The schema bounds factors to [0, 1]; tolerate exporter round-off, reject the rest.
        if np.any(arr < -1e-6) or np.any(arr > 1.0 + 1e-6):
            raise self._error(f"{what} {value!r} outside [0, 1]")
        return [float(x) for x in np.clip(arr, 0.0, 1.0)]

    def _texture_ref(self, info: Any, srgb: bool, label: str) -> TextureRef | None:
        if info is None:
            return None
        if not isinstance(info, dict):
            raise self._error(f"{label}: a textureInfo must be an object")
        texcoord = info.get("texCoord", 0)
        transform = IDENTITY_UV
        ext = info.get("extensions", {}).get("KHR_texture_transform")
        if ext is not None:
            transform = self._uv_transform(ext, label)
            texcoord = ext.get("texCoord", texcoord)
        if texcoord not in (0, 1) or isinstance(texcoord, bool):
            raise self._error(f"{label}: texCoord {texcoord} unsupported (TEXCOORD_0 and "
                              "TEXCOORD_1 only)")
        index = info.get("index")
        key = (index, srgb)
        if key not in self._textures:
            texture = self._load_texture(index, srgb, label)
            self._textures[key] = len(self.scene.textures)
            self.scene.textures.append(texture)
        return TextureRef(index=self._textures[key], texcoord=texcoord, transform=transform)

    def _uv_transform(self, ext: Any, label: str) -> tuple[float, ...]:
        """KHR_texture_transform: T(offset) R(rotation) S(scale) as a 2x3 row-major matrix."""
        if not isinstance(ext, dict):
            raise self._error(f"{label}: KHR_texture_transform must be an object")
        what = f"{label} KHR_texture_transform"
        ox, oy = self._vector(ext.get("offset", [0, 0]), 2, f"{what} offset")
        sx, sy = self._vector(ext.get("scale", [1, 1]), 2, f"{what} scale")
        (r,) = self._vector([ext.get("rotation", 0.0)], 1, f"{what} rotation")
        c, s = math.cos(r), math.sin(r)
        # uv' = T R S (u, v, 1) with R's rows (c, s) and (-s, c): the convention of the glTF
        # Sample Viewer, three.js, Babylon.js and Blender and of the extension's own example
        # (offset (0, 1), rotation pi/2, scale 0.5 reads the image's lower-left quadrant,
        # turned clockwise). The extension's GLSL listing has the opposite sign (KhronosGroup
        # glTF issue 1563); followed literally it reads the upper-right quadrant.
        return (c * sx, s * sy, float(ox), -s * sx, c * sy, float(oy))
