"""What the ``rosetta_*`` convention scenes are built from (scenes/corpus.py): the camera and
image layout, each panel's cell of the grid, the colour-grid texture and every glTF value the
panels carry. The image each scene must show is the oracle's answer key
(oracle/verdicts/loader/closed_forms.py), derived from these and the glTF specification's words,
never from a renderer or the loader.

Every convention scene has the same layout: the camera at the origin looking along -Z (yfov 90
deg, so tan(yfov / 2) = 1) over a 96 x 64 image (aspect 1.5: 3 x 2 world units at z = -1), and
six panels, one per convention, in a 3 x 2 grid of cells 32 pixels (one world unit at z = -1)
a side, an emissive rectangle each, parallel to the image plane. Every scene is lit by its
panels alone (no environment, no light; base colours black).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

WIDTH, HEIGHT = 96, 64
PIXELS_PER_UNIT = 32  # at z = -1 with tan(yfov / 2) = 1 and HEIGHT = 64
YFOV = math.pi / 2
COLUMNS = 3  # the panels' grid: COLUMNS x 2 cells
CELLS = 4  # the grid texture: CELLS x CELLS colour cells
TEXELS_PER_CELL = 8
TEXTURE_SIZE = CELLS * TEXELS_PER_CELL


def grid_colours() -> np.ndarray:
    """(CELLS, CELLS, 3) uint8 sRGB: 16 distinct colours, cell [row, column], row 0 at the top."""
    i, j = np.meshgrid(np.arange(CELLS), np.arange(CELLS), indexing="ij")
    rgb = np.stack([30 + 70 * j, 30 + 70 * i, 240 - 30 * (i + j)], axis=-1)
    return rgb.astype(np.uint8)


def grid_texture() -> np.ndarray:
    """The grid as a (TEXTURE_SIZE, TEXTURE_SIZE, 3) image, top row first (glTF's v = 0)."""
    return np.repeat(np.repeat(grid_colours(), TEXELS_PER_CELL, 0), TEXELS_PER_CELL, 1)


@dataclass(frozen=True)
class Cell:
    """One panel's place: its cell of the 3 x 2 grid (row 0 at the top)."""

    name: str
    column: int
    row: int

    def cell_rect(self) -> tuple[float, float, float, float]:
        """The cell's image rectangle in pixels (x0, y0, x1, y1)."""
        x0, y0 = self.column * PIXELS_PER_UNIT, self.row * PIXELS_PER_UNIT
        return float(x0), float(y0), float(x0 + PIXELS_PER_UNIT), float(y0 + PIXELS_PER_UNIT)

    def world_centre(self) -> tuple[float, float, float]:
        """The cell's centre on the plane z = -1 (x right, y up)."""
        return (self.column - 1.0, 0.5 - self.row, -1.0)


def _grid(*names: str) -> tuple[Cell, ...]:
    """Six panels in reading order: the top row left to right, then the bottom row."""
    return tuple(Cell(n, k % COLUMNS, k // COLUMNS) for k, n in enumerate(names))


# The panels of each scene, in the order the corpus writes them and the closed forms label them.
LAYOUT: dict[str, tuple[Cell, ...]] = {
    "rosetta_texture_transform": _grid("offset", "rotation", "scale", "example", "all",
                                       "texcoord"),
    "rosetta_materials": _grid("strength", "emissive_srgb", "mask_default_cut",
                               "mask_at_cutoff", "single_sided_back", "double_sided_back"),
    "rosetta_geometry": _grid("trs", "u8_positions", "sparse", "matrix", "hierarchy",
                              "camera_yfov"),
}


def cells(scene: str) -> dict[str, Cell]:
    """Panel name -> its cell, for one scene of LAYOUT."""
    return {c.name: c for c in LAYOUT[scene]}


# -- the panels' glTF values: the corpus writes these, the closed forms follow them ------------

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
# Each geometry panel's emission, by panel name (rosetta_geometry's LAYOUT).
GEOMETRY_EMISSION = {"trs": TRS_EMISSION, "u8_positions": U8_EMISSION,
                     "sparse": SPARSE_EMISSION, "matrix": MATRIX_EMISSION,
                     "hierarchy": HIERARCHY_EMISSION, "camera_yfov": YFOV_EMISSION}
