"""The scene model: plain dataclasses and numpy arrays, loaded once and fed to both renderers.

Conventions (shared by the Vulkan pass and the Mitsuba exporter):
- World space is glTF's: right-handed, +Y up, metres. Cameras look along their local -Z.
- Meshes keep their object-space vertices; an Instance places one Mesh with a 4x4 row-major
  object-to-world matrix (numpy convention: ``p_world = M @ [p, 1]``).
- Triangle winding is glTF's (counter-clockwise front faces in object space); instances whose
  matrix has a negative determinant flip the winding, which both renderers must honour.
- Texture images are stored top row first (glTF and Mitsuba agree: uv (0, 0) is the top-left).
- Radiance and colours are linear Rec.709 RGB, except textures flagged ``srgb``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from pathlib import Path

import numpy as np


class AlphaMode(IntEnum):
    OPAQUE = 0
    MASK = 1
    BLEND = 2


@dataclass
class Texture:
    """An 8-bit RGBA image (H, W, 4) uint8, top row first, with its glTF sampler wrap modes."""

    name: str
    pixels: np.ndarray
    srgb: bool
    source: Path | None = None  # the file it came from, for error messages and cache hashes
    wrap_s: int = 10497  # glTF/OpenGL enums: 10497 REPEAT, 33071 CLAMP_TO_EDGE, 33648 MIRRORED
    wrap_t: int = 10497


IDENTITY_UV = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0)


@dataclass
class TextureRef:
    index: int  # into Scene.textures
    texcoord: int = 0  # TEXCOORD_0 or TEXCOORD_1 (glTF texCoord, or KHR_texture_transform's)
    # KHR_texture_transform as a 2x3 affine map, row-major: u' = t0 u + t1 v + t2,
    # v' = t3 u + t4 v + t5 (offset x rotation x scale, in the extension's order)
    transform: tuple[float, float, float, float, float, float] = IDENTITY_UV


@dataclass
class Material:
    name: str = "default"
    base_color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    base_color_texture: TextureRef | None = None
    metallic: float = 1.0
    roughness: float = 1.0
    metallic_roughness_texture: TextureRef | None = None  # B = metallic, G = roughness
    normal_texture: TextureRef | None = None
    normal_scale: float = 1.0
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)  # already times emissive_strength
    emissive_texture: TextureRef | None = None
    alpha_mode: AlphaMode = AlphaMode.OPAQUE
    alpha_cutoff: float = 0.5
    double_sided: bool = False

    @property
    def is_emissive(self) -> bool:
        return max(self.emissive) > 0.0


@dataclass
class Mesh:
    """One glTF primitive (triangles) with one material, in object space."""

    name: str
    positions: np.ndarray  # (N, 3) float32
    indices: np.ndarray  # (M, 3) uint32
    material: int  # into Scene.materials
    normals: np.ndarray | None = None  # (N, 3) float32
    texcoords: np.ndarray | None = None  # (N, 2) float32
    tangents: np.ndarray | None = None  # (N, 4) float32, w = bitangent sign
    texcoords1: np.ndarray | None = None  # (N, 2) float32, TEXCOORD_1
    colors: np.ndarray | None = None  # (N, 4) float32 linear COLOR_0 (RGB files: alpha 1)


@dataclass
class Instance:
    mesh: int  # into Scene.meshes
    to_world: np.ndarray  # (4, 4) float64


@dataclass
class Camera:
    """A pinhole camera. ``to_world`` maps camera space (looking along -Z, +Y up) to world."""

    to_world: np.ndarray  # (4, 4) float64
    yfov: float  # radians, full vertical field of view
    znear: float = 0.01

    @property
    def position(self) -> np.ndarray:
        return self.to_world[:3, 3].copy()


@dataclass
class DirectionalLight:
    """KHR_lights_punctual directional light: shines along ``direction`` (the node's -Z)."""

    direction: np.ndarray  # (3,) unit vector of propagation
    irradiance: tuple[float, float, float]  # colour * intensity, W/m^2 per channel (linear)


@dataclass
class EnvMap:
    """A lat-long environment in Mitsuba's ``envmap`` orientation (see docs/conventions.md)."""

    pixels: np.ndarray  # (H, W, 3) float32 linear radiance, row 0 = +Y (north pole)
    source: Path | None = None
    scale: float = 1.0
    rotation_y_deg: float = 0.0  # rotation of the map about world +Y


@dataclass
class Scene:
    meshes: list[Mesh] = field(default_factory=list)
    instances: list[Instance] = field(default_factory=list)
    materials: list[Material] = field(default_factory=list)
    textures: list[Texture] = field(default_factory=list)
    camera: Camera | None = None
    lights: list[DirectionalLight] = field(default_factory=list)
    env: EnvMap | None = None
    source: Path | None = None  # the glTF / manifest it came from
    files: list[Path] = field(default_factory=list)  # every file read, for cache keys

    @property
    def has_alpha(self) -> bool:
        used = {self.meshes[i.mesh].material for i in self.instances}
        return any(self.materials[m].alpha_mode != AlphaMode.OPAQUE for m in used)

    @property
    def has_textures(self) -> bool:
        return bool(self.textures)

    @property
    def triangle_count(self) -> int:
        return sum(len(self.meshes[i.mesh].indices) for i in self.instances)
