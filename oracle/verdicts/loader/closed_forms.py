"""Closed-form answers for the loader's conventions: the image each ``rosetta_*`` convention
scene must show (the scenes' parameters are scenes/rosetta_parameters.py, built by
scenes/corpus.py), derived here from the glTF specification's words and never from either
renderer or from the loader: the answer key of the checks on scenes/.

A panel is an emissive rectangle parallel to the image plane, so what a pixel sees is exact: the
emission times the fraction of the pixel's box (the Vulkan pass's pixel filter) that the panel
covers; a textured panel is judged only where a pixel's whole footprint, widened by one texel
for bilinear filtering, falls in one colour cell.

The contract: ``expected(name)`` returns (expected linear RGB image, boolean mask of judged
pixels, per-pixel region labels); a pixel outside the mask has no closed form here. Every scene
is lit by its panels alone, so nothing but emission reaches the camera.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scenes.rosetta_parameters import (
    CELLS,
    EMISSIVE_FACTOR,
    EMISSIVE_STRENGTH,
    GEOMETRY_EMISSION,
    GREY_SRGB,
    HEIGHT,
    MASK_BEHIND,
    MASK_FRONT,
    PIXELS_PER_UNIT,
    SIDES_EMISSION,
    SPARSE_X,
    TEXTURE_SIZE,
    TT_ALL,
    TT_EXAMPLE,
    TT_OFFSET,
    TT_ROTATION,
    TT_SCALE,
    TT_TEXCOORD,
    U8_EXTENT,
    WIDTH,
    Cell,
    cells,
    grid_colours,
)


def srgb_eotf(c: np.ndarray | float) -> np.ndarray:
    """IEC 61966-2-1, the decode glTF names for colour textures, of values in [0, 1]."""
    # Written out here, not imported: the answer key uses no renderer's code. Each renderer has
    # its own, of 8-bit texels: reference.textures.srgb_to_linear (float64, the Mitsuba
    # export's) and vulkan_pt.gpu_scene.srgb_texels_to_linear (the float32 upload table).
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def uv_matrix(offset: Sequence[float] = (0.0, 0.0), rotation: float = 0.0,
              scale: Sequence[float] = (1.0, 1.0)) -> np.ndarray:
    """KHR_texture_transform as a 3x3 matrix on column vectors (u, v, 1): T(offset) R S(scale).

    R's rows are (cos, sin) and (-sin, cos): with glTF's v pointing down the image, the
    extension's example (offset (0, 1), rotation pi/2, scale 0.5) then reads exactly the lower
    left quadrant of the image, rotated clockwise 90 deg, which its text says it does.
    """
    c, s = math.cos(rotation), math.sin(rotation)
    t = np.array([[1, 0, offset[0]], [0, 1, offset[1]], [0, 0, 1]], dtype=np.float64)
    r = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]], dtype=np.float64)
    sc = np.diag([scale[0], scale[1], 1.0])
    return t @ r @ sc


@dataclass(frozen=True)
class Panel:
    """One convention's panel: its cell (the scene's layout), what the glTF says, and what a
    pixel there must show. ``rect`` is the panel's image rectangle in pixels (x0, y0, x1, y1),
    None for the whole cell; ``texture_map`` maps the panel's own uv (0, 0 at its top-left
    corner) to the grid texture's uv (3x3, column vectors), None for a constant ``radiance``."""

    cell: Cell
    convention: str  # the row of docs/gltf-features.md it proves
    radiance: tuple[float, float, float] = (0.0, 0.0, 0.0)
    texture_map: np.ndarray | None = None
    rect: tuple[float, float, float, float] | None = None

    @property
    def name(self) -> str:
        return self.cell.name


def texture_transform_panels() -> list[Panel]:
    m = uv_matrix
    c = cells("rosetta_texture_transform")
    mirror_u = np.array([[-1.0, 0, 1], [0, 1, 0], [0, 0, 1]])  # TEXCOORD_1 = (1 - u, v)
    return [
        Panel(c["offset"], "KHR_texture_transform offset",
              texture_map=m(offset=TT_OFFSET["offset"])),
        Panel(c["rotation"], "KHR_texture_transform rotation sign",
              texture_map=m(rotation=TT_ROTATION["rotation"])),
        Panel(c["scale"], "KHR_texture_transform anisotropic scale",
              texture_map=m(scale=TT_SCALE["scale"])),
        Panel(c["example"], "KHR_texture_transform: the extension's example",
              texture_map=m(**{k: v for k, v in TT_EXAMPLE.items()})),
        Panel(c["all"], "KHR_texture_transform T R S order",
              texture_map=m(TT_ALL["offset"], TT_ALL["rotation"], TT_ALL["scale"])),
        Panel(c["texcoord"], "KHR_texture_transform texCoord override",
              texture_map=m(offset=TT_TEXCOORD["offset"]) @ mirror_u),
    ]


def material_panels() -> list[Panel]:
    strength = tuple(f * EMISSIVE_STRENGTH for f in EMISSIVE_FACTOR)
    grey = float(srgb_eotf(GREY_SRGB / 255.0))
    c = cells("rosetta_materials")
    return [
        Panel(c["strength"], "KHR_materials_emissive_strength", radiance=strength),
        Panel(c["emissive_srgb"], "emissiveTexture is sRGB", radiance=(grey, grey, grey)),
        Panel(c["mask_default_cut"], "alphaCutoff default 0.5 (below: cut)",
              radiance=MASK_BEHIND),
        Panel(c["mask_at_cutoff"], "alphaCutoff boundary (alpha = cutoff: kept)",
              radiance=MASK_FRONT),
        Panel(c["single_sided_back"], "doubleSided default false", radiance=(0.0, 0.0, 0.0)),
        Panel(c["double_sided_back"], "doubleSided true", radiance=SIDES_EMISSION),
    ]


def geometry_panels() -> list[Panel]:
    def rect(x0: float, y0: float, x1: float, y1: float) -> tuple:
        """World rectangle on z = -1 (x0 < x1, y0 < y1, y up) as an image rectangle."""
        return (WIDTH / 2 + x0 * PIXELS_PER_UNIT, HEIGHT / 2 - y1 * PIXELS_PER_UNIT,
                WIDTH / 2 + x1 * PIXELS_PER_UNIT, HEIGHT / 2 - y0 * PIXELS_PER_UNIT)

    u8 = U8_EXTENT / 255.0
    c = cells("rosetta_geometry")
    e = GEOMETRY_EMISSION  # an emission-only panel shows its own emission
    return [
        # centre (-1, 0.5): 0.5 wide x 1 tall after T R S
        Panel(c["trs"], "node TRS = T R S", radiance=e["trs"],
              rect=rect(-1.25, 0.0, -0.75, 1.0)),
        # u8 positions from the cell's lower-left corner (-0.5, 0)
        Panel(c["u8_positions"], "normalized unsigned byte = c / 255",
              radiance=e["u8_positions"], rect=rect(-0.5, 0.0, -0.5 + u8, u8)),
        # a quad of the cell's left half, its right vertices moved to x = 1 + 0.25 - 0.5
        Panel(c["sparse"], "sparse substitution", radiance=e["sparse"],
              rect=rect(0.5, 0.0, 1.0 + SPARSE_X, 1.0)),
        # node matrix translation (0.5, -0.5, 0) read column-major, the cell's left half
        Panel(c["matrix"], "node matrix is column-major", radiance=e["matrix"],
              rect=rect(-1.5, -1.0, -1.0, 0.0)),
        # parent rotation 90 deg about +Z applied after the child's translation (0, 0.25, 0):
        # the 0.5 x 0.5 quad lands at x - 0.25 of the parent's origin
        Panel(c["hierarchy"], "world = parent x child", radiance=e["hierarchy"],
              rect=rect(-0.5, -0.75, 0.0, -0.25)),
        # a 2 x 2 quad at z = -2: with yfov the vertical angle, it covers the cell exactly
        Panel(c["camera_yfov"], "camera yfov: vertical, radians", radiance=e["camera_yfov"]),
    ]


PANELS = {
    "rosetta_texture_transform": texture_transform_panels,
    "rosetta_materials": material_panels,
    "rosetta_geometry": geometry_panels,
}
# What the background shows where no panel is: black (emission only), or the uniform env.
BACKGROUND = {"rosetta_texture_transform": 0.0, "rosetta_materials": 0.0,
              "rosetta_geometry": 0.0}


def _coverage(rect: tuple[float, float, float, float], w: int, h: int) -> np.ndarray:
    """Fraction of each pixel box [x, x+1] x [y, y+1] inside ``rect``."""
    x0, y0, x1, y1 = rect
    xs, ys = np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64)
    cx = np.clip(np.minimum(xs + 1, x1) - np.maximum(xs, x0), 0.0, 1.0)
    cy = np.clip(np.minimum(ys + 1, y1) - np.maximum(ys, y0), 0.0, 1.0)
    return cy[:, None] * cx[None, :]


def _textured(panel: Panel, out: np.ndarray, judged: np.ndarray) -> None:
    """Pixels of a textured panel whose footprint, widened by one texel, stays in one cell."""
    x0, y0, x1, y1 = (int(v) for v in panel.cell.cell_rect())
    colours = srgb_eotf(grid_colours() / 255.0)
    m = panel.texture_map
    assert m is not None
    margin = 1.0 / TEXTURE_SIZE
    for py in range(y0, y1):
        for px in range(x0, x1):
            corners = np.array([[(px + dx - x0) / PIXELS_PER_UNIT,
                                 (py + dy - y0) / PIXELS_PER_UNIT, 1.0]
                                for dx in (0, 1) for dy in (0, 1)])
            uv = corners @ m.T
            lo = np.floor((uv[:, :2].min(axis=0) - margin) * CELLS)
            hi = np.floor((uv[:, :2].max(axis=0) + margin) * CELLS)
            if np.all(lo == hi):
                column, row = (int(v) % CELLS for v in lo)  # REPEAT wrapping
                out[py, px] = colours[row, column]
                judged[py, px] = True


def expected(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(expected (H, W, 3) linear radiance, judged (H, W) bool, region (H, W) int: the index of
    the panel a pixel belongs to, -1 for the background)."""
    out = np.full((HEIGHT, WIDTH, 3), BACKGROUND[name], dtype=np.float64)
    judged = np.zeros((HEIGHT, WIDTH), dtype=bool)
    region = np.full((HEIGHT, WIDTH), -1, dtype=np.int64)
    for k, panel in enumerate(PANELS[name]()):
        x0, y0, x1, y1 = (int(v) for v in panel.cell.cell_rect())
        region[y0:y1, x0:x1] = k
        if panel.texture_map is not None:
            _textured(panel, out, judged)
            continue
        rect = panel.rect or panel.cell.cell_rect()
        cover = _coverage(rect, WIDTH, HEIGHT)[y0:y1, x0:x1, None]
        background = out[y0:y1, x0:x1]
        out[y0:y1, x0:x1] = cover * np.asarray(panel.radiance) + (1.0 - cover) * background
        judged[y0:y1, x0:x1] = True
    return out, judged, region
