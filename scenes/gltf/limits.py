"""What the glTF reader accepts: the supported extensions and the size limits on hostile input."""

from __future__ import annotations

SUPPORTED_EXTENSIONS = frozenset({
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
})
MAX_TEXTURE_SIDE = 16384
# 64 M texels (8192 x 8192, 256 MiB as RGBA8): a few kilobytes of PNG can claim 16384 x 16384,
# which would decode to 1 GiB; refused from the header before decoding.
MAX_TEXTURE_PIXELS = 1 << 26
MAX_TRIANGLES = 50_000_000  # instanced, over the whole scene
MAX_JSON_BYTES = 64 << 20  # a .gltf file or a GLB's JSON chunk; data: URIs included
# An accessor without a bufferView is all zeros: memory the file does not pay for, so bounded.
MAX_ZERO_ACCESSOR_BYTES = 64 << 20
# glTF's rotations are unit quaternions; exporters round them, a broken one is far off.
ROTATION_UNIT_TOLERANCE = 1e-3
