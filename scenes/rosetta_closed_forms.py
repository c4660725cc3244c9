"""Closed-form answers for the loader's conventions: the parameters of the ``rosetta_*``
convention scenes (built in scenes/corpus.py) and the image each must show, derived here from
the glTF specification's words and never from either renderer or from the loader.

Every convention scene has the same layout: the camera at the origin looking along -Z (yfov 90
deg, so tan(yfov / 2) = 1) over a 96 x 64 image (aspect 1.5: 3 x 2 world units at z = -1), and
six panels, one per convention, in a 3 x 2 grid of cells 32 pixels (one world unit at z = -1)
a side. A panel is an emissive rectangle parallel to the image plane, so what a pixel sees is
exact: the emission times the fraction of the pixel's box (the Vulkan pass's pixel filter) that
the panel covers; a textured panel is judged only where a pixel's whole footprint, widened by
one texel for bilinear filtering, falls in one colour cell.

The contract: ``expected(name)`` returns (expected linear RGB image, boolean mask of judged
pixels, per-pixel region labels); a pixel outside the mask has no closed form here. Every
scene is lit by its panels alone (no environment, no light; base colours black), so nothing but
emission reaches the camera.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

WIDTH, HEIGHT = 96, 64
PIXELS_PER_UNIT = 32  # at z = -1 with tan(yfov / 2) = 1 and HEIGHT = 64
YFOV = math.pi / 2
CELLS = 4  # the grid texture: CELLS x CELLS colour cells
TEXELS_PER_CELL = 8
TEXTURE_SIZE = CELLS * TEXELS_PER_CELL


def srgb_to_linear(c: np.ndarray | float) -> np.ndarray:
    """IEC 61966-2-1, the decode glTF names for colour textures."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def grid_colours() -> np.ndarray:
    """(CELLS, CELLS, 3) uint8 sRGB: 16 distinct colours, cell [row, column], row 0 at the top."""
    i, j = np.meshgrid(np.arange(CELLS), np.arange(CELLS), indexing="ij")
    rgb = np.stack([30 + 70 * j, 30 + 70 * i, 240 - 30 * (i + j)], axis=-1)
    return rgb.astype(np.uint8)


def grid_texture() -> np.ndarray:
    """The grid as a (TEXTURE_SIZE, TEXTURE_SIZE, 3) image, top row first (glTF's v = 0)."""
    return np.repeat(np.repeat(grid_colours(), TEXELS_PER_CELL, 0), TEXELS_PER_CELL, 1)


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
    """One convention's panel: its cell of the 3 x 2 grid, what the glTF says, and what a pixel
    there must show. ``rect`` is the panel's image rectangle in pixels (x0, y0, x1, y1), None for
    the whole cell; ``texture_map`` maps the panel's own uv (0, 0 at its top-left corner) to the
    grid texture's uv (3x3, column vectors), None for a constant ``radiance``."""

    name: str
    convention: str  # the row of docs/gltf-features.md it proves
    column: int
    row: int
    radiance: tuple[float, float, float] = (0.0, 0.0, 0.0)
    texture_map: np.ndarray | None = None
    rect: tuple[float, float, float, float] | None = None

    def cell_rect(self) -> tuple[float, float, float, float]:
        x0, y0 = self.column * PIXELS_PER_UNIT, self.row * PIXELS_PER_UNIT
        return float(x0), float(y0), float(x0 + PIXELS_PER_UNIT), float(y0 + PIXELS_PER_UNIT)

    def world_centre(self) -> tuple[float, float, float]:
        """The cell's centre on the plane z = -1 (x right, y up)."""
        return (self.column - 1.0, 0.5 - self.row, -1.0)


# -- the scenes' parameters: the corpus builds from these, the closed forms below follow them --

TT_OFFSET = {"offset": [0.25, 0.5]}
TT_ROTATION = {"rotation": 0.5}
TT_SCALE = {"scale": [0.5, 1.5]}
TT_EXAMPLE = {"offset": [0.0, 1.0], "rotation": math.pi / 2, "scale": [0.5, 0.5]}
TT_ALL = {"offset": [0.1, 0.3], "rotation": 0.6, "scale": [1.5, 0.5]}
TT_TEXCOORD = {"offset": [0.0, 0.25], "texCoord": 1}  # TEXCOORD_1 = (1 - u, v)

EMISSIVE_FACTOR = (0.5, 0.25, 1.0)
EMISSIVE_STRENGTH = 3.0
GREY_SRGB = 128  # a uniform emissive texture: sRGB-decoded, 0.2158
MASK_FRONT = (1.0, 0.5, 0.0)  # emission of the MASK panels
MASK_BEHIND = (0.0, 0.5, 1.0)  # emission of the panel behind them, seen through a cut
MASK_ALPHA_BELOW = 0.45  # under the default cutoff 0.5: cut
MASK_ALPHA_AT = 0.5  # at the default cutoff: kept (alpha >= cutoff renders opaque)
SIDES_EMISSION = (0.8, 0.8, 0.8)

# TRS: scale (1, 0.5, 1) then rotation 90 deg about +Z: the unit quad becomes 0.5 wide, 1 tall.
TRS_SCALE = (1.0, 0.5, 1.0)
TRS_EMISSION = (1.0, 1.0, 1.0)
# KHR_mesh_quantization: positions as normalized unsigned bytes, the quad spanning [0, 200/255].
U8_EXTENT = 200
U8_EMISSION = (1.0, 0.6, 0.2)
# Sparse: the quad's right-hand vertices (indices 1 and 3) substituted to x = +0.25.
SPARSE_INDICES = (1, 3)
SPARSE_X = 0.25
SPARSE_EMISSION = (0.2, 1.0, 0.4)
MATRIX_EMISSION = (0.9, 0.3, 0.6)
HIERARCHY_EMISSION = (0.3, 0.3, 1.0)
YFOV_EMISSION = (0.7, 0.7, 0.2)


def texture_transform_panels() -> list[Panel]:
    m = uv_matrix
    mirror_u = np.array([[-1.0, 0, 1], [0, 1, 0], [0, 0, 1]])  # TEXCOORD_1 = (1 - u, v)
    return [
        Panel("offset", "KHR_texture_transform offset", 0, 0,
              texture_map=m(offset=TT_OFFSET["offset"])),
        Panel("rotation", "KHR_texture_transform rotation sign", 1, 0,
              texture_map=m(rotation=TT_ROTATION["rotation"])),
        Panel("scale", "KHR_texture_transform anisotropic scale", 2, 0,
              texture_map=m(scale=TT_SCALE["scale"])),
        Panel("example", "KHR_texture_transform: the extension's example", 0, 1,
              texture_map=m(**{k: v for k, v in TT_EXAMPLE.items()})),
        Panel("all", "KHR_texture_transform T R S order", 1, 1,
              texture_map=m(TT_ALL["offset"], TT_ALL["rotation"], TT_ALL["scale"])),
        Panel("texcoord", "KHR_texture_transform texCoord override", 2, 1,
              texture_map=m(offset=TT_TEXCOORD["offset"]) @ mirror_u),
    ]


def material_panels() -> list[Panel]:
    strength = tuple(f * EMISSIVE_STRENGTH for f in EMISSIVE_FACTOR)
    grey = float(srgb_to_linear(GREY_SRGB / 255.0))
    return [
        Panel("strength", "KHR_materials_emissive_strength", 0, 0, radiance=strength),
        Panel("emissive_srgb", "emissiveTexture is sRGB", 1, 0, radiance=(grey, grey, grey)),
        Panel("mask_default_cut", "alphaCutoff default 0.5 (below: cut)", 2, 0,
              radiance=MASK_BEHIND),
        Panel("mask_at_cutoff", "alphaCutoff boundary (alpha = cutoff: kept)", 0, 1,
              radiance=MASK_FRONT),
        Panel("single_sided_back", "doubleSided default false", 1, 1, radiance=(0.0, 0.0, 0.0)),
        Panel("double_sided_back", "doubleSided true", 2, 1, radiance=SIDES_EMISSION),
    ]


def geometry_panels() -> list[Panel]:
    def rect(column: int, row: int, x0: float, y0: float, x1: float, y1: float) -> tuple:
        """World rectangle on z = -1 (x0 < x1, y0 < y1, y up) as an image rectangle."""
        return (WIDTH / 2 + x0 * PIXELS_PER_UNIT, HEIGHT / 2 - y1 * PIXELS_PER_UNIT,
                WIDTH / 2 + x1 * PIXELS_PER_UNIT, HEIGHT / 2 - y0 * PIXELS_PER_UNIT)

    u8 = U8_EXTENT / 255.0
    return [
        # centre (-1, 0.5): 0.5 wide x 1 tall after T R S
        Panel("trs", "node TRS = T R S", 0, 0, radiance=TRS_EMISSION,
              rect=rect(0, 0, -1.25, 0.0, -0.75, 1.0)),
        # u8 positions from the cell's lower-left corner (-0.5, 0)
        Panel("u8_positions", "normalized unsigned byte = c / 255", 1, 0, radiance=U8_EMISSION,
              rect=rect(1, 0, -0.5, 0.0, -0.5 + u8, u8)),
        # a quad of the cell's left half, its right vertices moved to x = 1 + 0.25 - 0.5
        Panel("sparse", "sparse substitution", 2, 0, radiance=SPARSE_EMISSION,
              rect=rect(2, 0, 0.5, 0.0, 1.0 + SPARSE_X, 1.0)),
        # node matrix translation (0.5, -0.5, 0) read column-major, the cell's left half
        Panel("matrix", "node matrix is column-major", 0, 1, radiance=MATRIX_EMISSION,
              rect=rect(0, 1, -1.5, -1.0, -1.0, 0.0)),
        # parent rotation 90 deg about +Z applied after the child's translation (0, 0.25, 0):
        # the 0.5 x 0.5 quad lands at x - 0.25 of the parent's origin
        Panel("hierarchy", "world = parent x child", 1, 1, radiance=HIERARCHY_EMISSION,
              rect=rect(1, 1, -0.5, -0.75, 0.0, -0.25)),
        # a 2 x 2 quad at z = -2: with yfov the vertical angle, it covers the cell exactly
        Panel("camera_yfov", "camera yfov: vertical, radians", 2, 1, radiance=YFOV_EMISSION),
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
    x0, y0, x1, y1 = (int(v) for v in panel.cell_rect())
    colours = srgb_to_linear(grid_colours() / 255.0)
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
        x0, y0, x1, y1 = (int(v) for v in panel.cell_rect())
        region[y0:y1, x0:x1] = k
        if panel.texture_map is not None:
            _textured(panel, out, judged)
            continue
        rect = panel.rect or panel.cell_rect()
        cover = _coverage(rect, WIDTH, HEIGHT)[y0:y1, x0:x1, None]
        background = out[y0:y1, x0:x1]
        out[y0:y1, x0:x1] = cover * np.asarray(panel.radiance) + (1.0 - cover) * background
        judged[y0:y1, x0:x1] = True
    return out, judged, region
