"""The catalogue of deliberate loader defects: each is an exact, unique text replacement in one
file of a copy of the ``scenes`` package (paths relative to it), and names the loader checks
(oracle/verdicts/loader/checks.py) that must reject it, cheapest first. A find text that no
longer occurs exactly once fails loudly (oracle.catalogues.mutation.apply). Keep this data.

Both renderers read every scene through this loader, so none of these can show up as a
disagreement between them: `vpt validate` passes them by design. The checks named here compare
the loader with answers neither renderer computes (closed forms, the specification's words).
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from oracle.catalogues.mutation import Mutation, mutated_copy

_TT = "gltf/materials.py"

LOADER_MUTATIONS: tuple[Mutation, ...] = (
    # ---- KHR_texture_transform -----------------------------------------------------------
    Mutation(
        "texture_transform_listing_sign", _TT,
        "return (c * sx, s * sy, float(ox), -s * sx, c * sy, float(oy))",
        "return (c * sx, -s * sy, float(ox), s * sx, c * sy, float(oy))",
        "rotation with the sign of the extension's GLSL listing (glTF issue 1563): the example "
        "reads the upper-right quadrant",
        ("transform_matrices", "rosetta:rosetta_texture_transform"),
    ),
    Mutation(
        "texture_transform_tsr", _TT,
        "return (c * sx, s * sy, float(ox), -s * sx, c * sy, float(oy))",
        "return (c * sx, s * sx, float(ox), -s * sy, c * sy, float(oy))",
        "texture transform composed T S R: only visible with rotation and anisotropic scale",
        ("transform_matrices", "rosetta:rosetta_texture_transform"),
    ),
    Mutation(
        "texture_offset_dropped", _TT,
        "return (c * sx, s * sy, float(ox), -s * sx, c * sy, float(oy))",
        "return (c * sx, s * sy, 0.0, -s * sx, c * sy, 0.0)",
        "the transform's offset is dropped",
        ("transform_matrices", "rosetta:rosetta_texture_transform"),
    ),
    Mutation(
        "texture_scale_ignored", _TT,
        "return (c * sx, s * sy, float(ox), -s * sx, c * sy, float(oy))",
        "return (c, s, float(ox), -s, c, float(oy))",
        "the transform's scale is ignored",
        ("transform_matrices", "rosetta:rosetta_texture_transform"),
    ),
    Mutation(
        "texcoord_override_ignored", _TT,
        '            texcoord = ext.get("texCoord", texcoord)\n', "",
        "KHR_texture_transform's texCoord does not override the textureInfo's",
        ("texcoord_override", "rosetta:rosetta_texture_transform"),
    ),
    # ---- materials -----------------------------------------------------------------------
    Mutation(
        "mask_default_cutoff_quarter", _TT,
        'cutoff = float(mat.get("alphaCutoff", 0.5))',
        'cutoff = float(mat.get("alphaCutoff", 0.25))',
        "a MASK material without alphaCutoff is cut at 0.25 instead of 0.5",
        ("material_defaults", "rosetta:rosetta_materials"),
    ),
    Mutation(
        "emissive_strength_ignored", _TT,
        "emissive=tuple(e * strength for e in emissive),",
        "emissive=tuple(emissive),",
        "KHR_materials_emissive_strength is ignored",
        ("emissive_strength", "rosetta:rosetta_materials"),
    ),
    Mutation(
        "metallic_roughness_texture_srgb", _TT,
        'pbr.get("metallicRoughnessTexture"), False, label',
        'pbr.get("metallicRoughnessTexture"), True, label',
        "the metallic-roughness texture is flagged sRGB (decoded as colour)",
        ("srgb_slots",),
    ),
    Mutation(
        "emissive_texture_linear", _TT,
        'self._texture_ref(mat.get("emissiveTexture"), True, label)',
        'self._texture_ref(mat.get("emissiveTexture"), False, label)',
        "the emissive texture is read as linear data instead of sRGB",
        ("srgb_slots", "rosetta:rosetta_materials"),
    ),
    Mutation(
        "base_color_texture_linear", _TT,
        'self._texture_ref(pbr.get("baseColorTexture"), True, label)',
        'self._texture_ref(pbr.get("baseColorTexture"), False, label)',
        "the base colour texture is read as linear data instead of sRGB",
        ("srgb_slots",),
    ),
    Mutation(
        "double_sided_default_true", _TT,
        'double_sided=bool(mat.get("doubleSided", False)),',
        'double_sided=bool(mat.get("doubleSided", True)),',
        "doubleSided defaults to true",
        ("material_defaults", "rosetta:rosetta_materials", "cross_decode"),
    ),
    Mutation(
        "metallic_default_zero", _TT,
        'pbr.get("metallicFactor", 1.0)',
        'pbr.get("metallicFactor", 0.0)',
        "metallicFactor defaults to 0 instead of 1",
        ("material_defaults",),
    ),
    # ---- accessors -----------------------------------------------------------------------
    Mutation(
        "u8_normalized_by_256", "gltf/accessors.py",
        "5121: 255.0", "5121: 256.0",
        "normalized unsigned bytes divided by 256 instead of 255",
        ("normalized_ints", "rosetta:rosetta_geometry"),
    ),
    Mutation(
        "u16_normalized_by_65536", "gltf/accessors.py",
        "5123: 65535.0", "5123: 65536.0",
        "normalized unsigned shorts divided by 65536 instead of 65535",
        ("normalized_ints",),
    ),
    Mutation(
        "i8_normalized_by_128", "gltf/accessors.py",
        "5120: 127.0", "5120: 128.0",
        "normalized signed bytes divided by 128 instead of 127",
        ("normalized_ints",),
    ),
    Mutation(
        "sparse_indices_off_by_one", "gltf/accessors.py",
        "strided=False)[:, 0].astype(np.int64)\n",
        "strided=False)[:, 0].astype(np.int64) - 1\n",
        "sparse indices read one too low: the neighbouring vertices are substituted",
        ("sparse_substitution", "rosetta:rosetta_geometry", "cross_decode"),
    ),
    # ---- nodes and cameras ---------------------------------------------------------------
    Mutation(
        "node_trs_as_tsr", "gltf/nodes.py",
        "matrix[:3, :3] = _quat_to_matrix(q, self, index) * s[None, :]",
        "matrix[:3, :3] = s[:, None] * _quat_to_matrix(q, self, index)",
        "node TRS composed T S R: only visible with rotation and non-uniform scale",
        ("node_transforms", "rosetta:rosetta_geometry", "cross_decode"),
    ),
    Mutation(
        "node_matrix_row_major", "gltf/nodes.py",
        "matrix = values.reshape(4, 4).T  # glTF stores column-major",
        "matrix = values.reshape(4, 4)",
        "a node's matrix read row-major: its translation is lost",
        ("node_transforms", "rosetta:rosetta_geometry", "cross_decode"),
    ),
    Mutation(
        "child_times_parent", "gltf/nodes.py",
        "to_world = parent @ self._local_matrix(node, index)",
        "to_world = self._local_matrix(node, index) @ parent",
        "world transform composed child x parent",
        ("node_transforms", "rosetta:rosetta_geometry", "cross_decode"),
    ),
    Mutation(
        "quaternion_w_first", "gltf/nodes.py",
        "x, y, z, w = q / norm",
        "w, x, y, z = q / norm",
        "rotation quaternions read (w, x, y, z) instead of glTF's (x, y, z, w)",
        ("node_transforms", "rosetta:rosetta_geometry", "cross_decode"),
    ),
    Mutation(
        "yfov_as_degrees", "gltf/cameras.py",
        'yfov = float(persp.get("yfov", float("nan")))',
        'yfov = math.radians(float(persp.get("yfov", float("nan"))))',
        "the camera's yfov read as degrees",
        ("camera_yfov", "rosetta:rosetta_geometry", "cross_decode"),
    ),
)

BY_NAME = {m.name: m for m in LOADER_MUTATIONS}
# One entry per loader file the catalogue touches, plus the two the issue found uncaught by
# every test of the time (texture transform T S R, node TRS T S R): CI runs these.
REPRESENTATIVE = ("texture_transform_tsr", "node_trs_as_tsr", "mask_default_cutoff_quarter",
                  "u8_normalized_by_256", "yfov_as_degrees", "texcoord_override_ignored")


@contextmanager
def mutated_scenes(*mutations: Mutation) -> Iterator[Path]:
    """A temporary folder holding a copy of the ``scenes`` package with ``mutations`` applied
    (yields the folder, the parent of the copy: what the loader runner puts first)."""
    import scenes

    source = Path(scenes.__file__).resolve().parent
    with mutated_copy(source, "scenes", *mutations, prefix="vpt-loader-mutant-",
                      ignore=shutil.ignore_patterns("__pycache__")) as copy:
        yield copy.parent
