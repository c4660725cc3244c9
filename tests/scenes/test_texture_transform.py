"""KHR_texture_transform as the loader decodes it, against the extension's words: the example
(offset (0, 1), rotation pi/2, scale 0.5) "utilizes only the lower left quadrant of the source
image, rotated clockwise 90 deg", T R S order, and texCoord overriding the textureInfo's. The
closed form (oracle/verdicts/loader/closed_forms.uv_matrix) is pinned to the example first, then the
loader's matrix of each parameter alone and together is compared with it."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest

from oracle.verdicts.loader import closed_forms as cf
from oracle.verdicts.loader.checks import run_check
from scenes import procedural as pg
from scenes.gltf_builder import GltfBuilder, MaterialSpec
from scenes.gltf_loader import load_gltf

SCENES = Path(__file__).resolve().parents[2] / "scenes"


def _apply(m: np.ndarray, uv: tuple[float, float]) -> np.ndarray:
    return (m @ np.array([uv[0], uv[1], 1.0]))[:2]


def test_the_closed_form_reads_the_lower_left_quadrant_turned_clockwise():
    m = cf.uv_matrix(offset=(0.0, 1.0), rotation=math.pi / 2, scale=(0.5, 0.5))
    # The quad's corners (v down): its top-left shows the quadrant's bottom-left, its top-right
    # the quadrant's top-left: the quadrant u in [0, 0.5], v in [0.5, 1], turned clockwise.
    want = {(0, 0): (0.0, 1.0), (1, 0): (0.0, 0.5), (1, 1): (0.5, 0.5), (0, 1): (0.5, 1.0)}
    for corner, texel in want.items():
        assert np.allclose(_apply(m, corner), texel), corner


def test_the_glsl_listing_would_read_the_upper_right_quadrant():
    """The companion: the sign the extension's GLSL listing has (glTF issue 1563) fails the
    check above: it lands outside [0, 1] and wraps to the upper-right quadrant."""
    c, s = 0.0, 1.0
    listing = np.array([[c * 0.5, -s * 0.5, 0.0], [s * 0.5, c * 0.5, 1.0], [0, 0, 1]])
    centre = _apply(listing, (0.5, 0.5)) % 1.0
    assert centre[0] > 0.5 and centre[1] < 0.5  # upper right


def _loaded_transform(ext: dict, **info) -> tuple[tuple[float, ...], int]:
    b = GltfBuilder()
    tex = b.add_texture("t", np.zeros((2, 2, 3), np.uint8))
    mat = b.add_material(MaterialSpec("m", base_color_texture=tex, texture_info={
        "baseColorTexture": {**info, "extensions": {"KHR_texture_transform": ext}}}))
    quad = pg.quad(1.0, 1.0)
    b.add_node("q", mesh=b.add_mesh("q", material=mat, uvs1=quad.uvs, **quad.arrays()))
    with tempfile.TemporaryDirectory() as d:
        b.write(Path(d), "tt")
        ref = load_gltf(Path(d) / "tt.gltf").materials[0].base_color_texture
    return tuple(ref.transform), ref.texcoord


CASES = [
    ("offset alone", {"offset": [0.25, -0.5]}),
    ("rotation alone", {"rotation": 0.5}),
    ("rotation pi/2 alone", {"rotation": math.pi / 2}),
    ("anisotropic scale alone", {"scale": [0.5, 1.5]}),
    ("the extension's example", {"offset": [0, 1], "rotation": math.pi / 2, "scale": [0.5, 0.5]}),
    ("all, anisotropic", {"offset": [0.1, 0.3], "rotation": 0.6, "scale": [1.5, 0.5]}),
]


@pytest.mark.parametrize("ext", [c[1] for c in CASES], ids=[c[0] for c in CASES])
def test_loader_matrix_is_the_closed_form(ext):
    got, _ = _loaded_transform(ext)
    want = cf.uv_matrix(ext.get("offset", (0, 0)), ext.get("rotation", 0.0),
                        ext.get("scale", (1, 1)))
    assert np.allclose(np.reshape(got, (2, 3)), want[:2], atol=1e-9)


def test_rotation_and_anisotropic_scale_compose_t_r_s_not_t_s_r():
    ext = {"rotation": 0.6, "scale": [1.5, 0.5]}
    got = np.reshape(_loaded_transform(ext)[0], (2, 3))
    c, s = math.cos(0.6), math.sin(0.6)
    r = np.array([[c, s], [-s, c]])
    assert np.allclose(got[:, :2], r @ np.diag([1.5, 0.5]))
    assert not np.allclose(got[:, :2], np.diag([1.5, 0.5]) @ r)


def test_the_extensions_texcoord_overrides_the_texture_infos():
    assert _loaded_transform({"texCoord": 1}, texCoord=0)[1] == 1
    assert _loaded_transform({"offset": [0.5, 0]}, texCoord=1)[1] == 1  # none: the info's
    assert _loaded_transform({"offset": [0.5, 0]})[1] == 0


def test_the_corpus_scene_carries_the_closed_forms_matrices():
    """The loader check the catalogue uses, on the clean loader (and on the Rosetta scene)."""
    outcome = run_check("transform_matrices")
    assert outcome.passed, outcome.note
