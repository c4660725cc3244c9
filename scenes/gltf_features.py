"""What each unsupported glTF extension or feature costs the image: the words of the loader's
warnings, so that nothing a file contains is dropped in silence (docs/gltf-features.md is the
table of every feature)."""

from __future__ import annotations

# extension -> what the rendered image lacks when the extension is ignored
EXTENSION_EFFECTS: dict[str, str] = {
    "KHR_materials_clearcoat": "no clearcoat layer",
    "KHR_materials_transmission": "transmissive surfaces render opaque",
    "KHR_materials_volume": "no volume absorption (needs transmission too)",
    "KHR_materials_ior": "the index of refraction stays 1.5 (F0 = 0.04)",
    "KHR_materials_specular": "the specular strength and colour stay glTF's defaults",
    "KHR_materials_sheen": "no sheen on cloth-like materials",
    "KHR_materials_iridescence": "no thin-film iridescence",
    "KHR_materials_anisotropy": "highlights are isotropic",
    "KHR_materials_dispersion": "no dispersion",
    "KHR_materials_unlit": "unlit materials are shaded with lighting",
    "KHR_materials_pbrSpecularGlossiness": "specular-glossiness materials use their "
                                           "metal-roughness fallback or the default material",
    "KHR_materials_variants": "only the default material variant",
    "KHR_texture_basisu": "KTX2 textures are replaced by their PNG/JPEG fallback, if any",
    "EXT_texture_webp": "WebP textures are replaced by their PNG/JPEG fallback, if any",
    "EXT_texture_avif": "AVIF textures are replaced by their PNG/JPEG fallback, if any",
    "KHR_draco_mesh_compression": "compressed primitives use their uncompressed fallback",
    "EXT_meshopt_compression": "compressed buffer views use their uncompressed fallback",
    "EXT_mesh_gpu_instancing": "only each node's own instance (GPU instances are missing)",
    "KHR_animation_pointer": "the rest pose (no animation)",
    "KHR_xmp_json_ld": "nothing (metadata only)",
}
_UNKNOWN = "whatever it adds"


def extension_effect(name: str) -> str:
    return EXTENSION_EFFECTS.get(name, _UNKNOWN)
