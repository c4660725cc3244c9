"""Small Scene builders and statistics helpers for the reference tests (no glTF files needed)."""

from __future__ import annotations

import math

import numpy as np

from scenes.model import Camera, EnvMap, Instance, Material, Mesh, Scene


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """glTF camera-to-world: the camera looks along its local -Z."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    back = eye - target
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    true_up = np.cross(back, right)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, true_up, back, eye
    return m


def uv_sphere(radius: float = 1.0, n_lon: int = 64, n_lat: int = 32, inward: bool = False) -> Mesh:
    lat = np.linspace(0.0, math.pi, n_lat + 1)
    lon = np.linspace(0.0, 2.0 * math.pi, n_lon + 1)
    th, ph = np.meshgrid(lat, lon, indexing="ij")
    n = np.stack([np.sin(th) * np.sin(ph), np.cos(th), np.sin(th) * np.cos(ph)], -1).reshape(-1, 3)
    uv = np.stack([ph / (2 * math.pi), th / math.pi], -1).reshape(-1, 2)
    idx = []
    w = n_lon + 1
    for i in range(n_lat):
        for j in range(n_lon):
            a, b, c, d = i * w + j, i * w + j + 1, (i + 1) * w + j, (i + 1) * w + j + 1
            # counter-clockwise seen from outside (normal = +position)
            idx += [(a, c, b), (b, c, d)]
    indices = np.array(idx, dtype=np.uint32)
    normals = n.copy()
    if inward:
        indices = indices[:, [0, 2, 1]]
        normals = -normals
    return Mesh(
        name="sphere",
        positions=(n * radius).astype(np.float32),
        indices=indices,
        material=0,
        normals=normals.astype(np.float32),
        texcoords=uv.astype(np.float32),
    )


def quad(center, right, up, material: int = 0, name: str = "quad") -> Mesh:
    """A rectangle center +- right +- up, front face (ccw) towards cross(right, up)."""
    c, r, u = (np.asarray(v, dtype=np.float64) for v in (center, right, up))
    p = np.array([c - r - u, c + r - u, c + r + u, c - r + u])
    n = np.cross(r, u)
    n /= np.linalg.norm(n)
    return Mesh(
        name=name,
        positions=p.astype(np.float32),
        indices=np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32),
        material=material,
        normals=np.tile(n, (4, 1)).astype(np.float32),
        texcoords=np.array([[0, 1], [1, 1], [1, 0], [0, 0]], dtype=np.float32),
    )


def uniform_env(radiance: float = 1.0, w: int = 16, h: int = 8) -> EnvMap:
    return EnvMap(pixels=np.full((h, w, 3), radiance, dtype=np.float32))


def scene_of(
    meshes, materials, camera: Camera, env: EnvMap | None = None, transforms=None
) -> Scene:
    transforms = transforms or [np.eye(4)] * len(meshes)
    return Scene(
        meshes=list(meshes),
        instances=[Instance(mesh=k, to_world=np.asarray(t)) for k, t in enumerate(transforms)],
        materials=list(materials),
        camera=camera,
        env=env,
    )


def furnace_scene(metallic=1.0, roughness=0.5, base=1.0, env_radiance=1.0) -> Scene:
    mat = Material(
        name="furnace", base_color=(base, base, base, 1.0), metallic=metallic, roughness=roughness
    )
    cam = Camera(to_world=look_at((0, 0, 4), (0, 0, 0)), yfov=math.radians(30))
    return scene_of([uv_sphere()], [mat], cam, uniform_env(env_radiance))


def z_scores(mean_a, var_a, mean_b, var_b) -> np.ndarray:
    """Two-sample per-pixel z scores from means and variances of the means."""
    var = np.asarray(var_a) + np.asarray(var_b)
    return (np.asarray(mean_a) - np.asarray(mean_b)) / np.sqrt(np.maximum(var, 1e-30))


def write_tiny_gltf(path, emissive=(1.0, 0.5, 0.25), yfov=0.8) -> None:
    """A camera at the origin looking down -Z at an emissive quad at z = -3 (embedded buffer)."""
    import base64
    import json

    pos = np.array([[-1, -1, -3], [1, -1, -3], [1, 1, -3], [-1, 1, -3]], dtype=np.float32)
    idx = np.array([0, 1, 2, 0, 2, 3], dtype=np.uint16)
    blob = pos.tobytes() + idx.tobytes()
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"camera": 0}, {"mesh": 0}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": yfov, "znear": 0.01}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "materials": [
            {
                "emissiveFactor": list(emissive),
                "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1]},
            }
        ],
        "buffers": [
            {
                "byteLength": len(blob),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode(),
            }
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 12},
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 4,
                "type": "VEC3",
                "min": [-1, -1, -3],
                "max": [1, 1, -3],
            },
            {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
    }
    path.write_text(json.dumps(doc))
