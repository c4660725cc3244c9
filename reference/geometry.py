"""World-space triangle meshes for the exporter: one per instance, winding and frames corrected.

Instances are baked into world space (rather than handed to Mitsuba as instance transforms) so
that the winding rule, normal and tangent transforms are ours and visible in one place:
- positions: p_w = M p + t; normals: normalize(M^-T n); tangents: normalize(M t.xyz), and the
  bitangent sign w times sign(det M), so that B_w = w_w cross(N_w, T_w) is the image M B of B;
- det M < 0 swaps two indices of every triangle: glTF front faces stay front faces (the
  mirrored object must look like a mirror image, not inside out).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scenes.errors import InputError
from scenes.model import Scene

DET_EPS = 1e-12


@dataclass
class WorldMesh:
    name: str
    positions: np.ndarray  # (N, 3) float32, world space
    indices: np.ndarray  # (M, 3) uint32, counter-clockwise front faces in world space
    normals: np.ndarray  # (N, 3) float32, unit
    material: int
    texcoords: np.ndarray | None = None  # (N, 2) float32, unchanged from glTF
    tangents: np.ndarray | None = None  # (N, 4) float32, xyz unit, w = +-1
    texcoords1: np.ndarray | None = None  # (N, 2) float32, TEXCOORD_1 unchanged
    colors: np.ndarray | None = None  # (N, 4) float32, COLOR_0 (linear RGBA)

    def face_normals(self) -> np.ndarray:
        """(M, 3) geometric normals cross(p1 - p0, p2 - p0), normalised (zero for degenerate)."""
        p = self.positions.astype(np.float64)
        i = self.indices.astype(np.int64)
        n = np.cross(p[i[:, 1]] - p[i[:, 0]], p[i[:, 2]] - p[i[:, 0]])
        length = np.linalg.norm(n, axis=1, keepdims=True)
        return n / np.where(length > 0.0, length, 1.0)


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return v / np.where(length > 0.0, length, 1.0)


def world_mesh(scene: Scene, instance_index: int) -> WorldMesh:
    inst = scene.instances[instance_index]
    if not 0 <= inst.mesh < len(scene.meshes):
        raise InputError(scene.source, f"instance {instance_index}: mesh {inst.mesh} out of range")
    mesh = scene.meshes[inst.mesh]
    if not 0 <= mesh.material < len(scene.materials):
        raise InputError(scene.source, f"mesh {mesh.name!r}: material {mesh.material} out of range")
    m = np.asarray(inst.to_world, dtype=np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise InputError(scene.source, f"instance {instance_index}: to_world is not a finite 4x4")
    linear = m[:3, :3]
    det = float(np.linalg.det(linear))
    if abs(det) < DET_EPS:
        raise InputError(scene.source, f"instance {instance_index}: singular transform (det 0)")

    p = mesh.positions.astype(np.float64) @ linear.T + m[:3, 3]
    indices = np.asarray(mesh.indices, dtype=np.uint32).reshape(-1, 3)
    if det < 0.0:
        indices = indices[:, [0, 2, 1]]
    normal_matrix = np.linalg.inv(linear).T
    texcoords, tangents = mesh.texcoords, mesh.tangents
    texcoords1, colors = mesh.texcoords1, mesh.colors
    if mesh.normals is not None:
        normals = _unit(mesh.normals.astype(np.float64) @ normal_matrix.T)
    else:  # flat shading: one vertex per triangle corner, carrying its face's normal
        corners = indices.reshape(-1).astype(np.int64)
        p = p[corners]
        texcoords = None if texcoords is None else texcoords[corners]
        tangents = None if tangents is None else tangents[corners]
        texcoords1 = None if texcoords1 is None else texcoords1[corners]
        colors = None if colors is None else colors[corners]
        indices = np.arange(len(p), dtype=np.uint32).reshape(-1, 3)
        face = np.cross(p[1::3] - p[0::3], p[2::3] - p[0::3])
        normals = np.repeat(_unit(face), 3, axis=0)
    if tangents is not None:
        t = tangents.astype(np.float64)
        xyz = _unit(t[:, :3] @ linear.T)
        w = np.where(t[:, 3] < 0.0, -1.0, 1.0) * np.sign(det)
        tangents = np.concatenate([xyz, w[:, None]], axis=1).astype(np.float32)

    return WorldMesh(
        name=f"inst{instance_index}_{mesh.name}",
        positions=p.astype(np.float32),
        indices=indices,
        normals=normals.astype(np.float32),
        material=mesh.material,
        texcoords=None if texcoords is None else texcoords.astype(np.float32),
        tangents=tangents,
        texcoords1=None if texcoords1 is None else texcoords1.astype(np.float32),
        colors=None if colors is None else colors.astype(np.float32),
    )
