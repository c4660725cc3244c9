"""Scene loading: glTF files or scene manifests, plus an optional environment map."""

from __future__ import annotations

from pathlib import Path

from scenes.env_io import load_env, read_env
from scenes.errors import InputError
from scenes.gltf_loader import load_gltf
from scenes.manifest import Manifest, load_manifest
from scenes.model import (
    AlphaMode,
    Camera,
    DirectionalLight,
    EnvMap,
    Instance,
    Material,
    Mesh,
    Scene,
    Texture,
    TextureRef,
)

__all__ = [
    "AlphaMode",
    "Camera",
    "DirectionalLight",
    "EnvMap",
    "Instance",
    "Manifest",
    "Material",
    "Mesh",
    "Scene",
    "Texture",
    "TextureRef",
    "load_env",
    "load_gltf",
    "load_manifest",
    "load_scene",
    "read_env",
]


def load_scene(
    path: Path,
    env: Path | None = None,
    strict: bool = False,
    *,
    env_scale: float | None = None,
    env_rotation_deg: float | None = None,
) -> tuple[Scene, Manifest | None]:
    """Load a .gltf / .glb, or a .json manifest and the glTF it names.

    ``env`` overrides the manifest's env map file; ``env_scale`` / ``env_rotation_deg`` override
    the manifest's values (defaults 1 and 0 without a manifest). The scene must have a camera.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "scene file not found")
    suffix = path.suffix.lower()
    manifest: Manifest | None = None
    if suffix in (".gltf", ".glb"):
        scene = load_gltf(path, strict=strict)
    elif suffix == ".json":
        manifest = load_manifest(path)
        scene = load_gltf(manifest.gltf, strict=strict)
        scene.files.insert(0, path)
    else:
        raise InputError(path, f"unknown scene type {suffix!r} (expected .gltf, .glb or .json)")
    if scene.camera is None:
        raise InputError(scene.source, "no perspective camera")

    env_path = Path(env) if env is not None else (manifest.env if manifest else None)
    if env_path is not None:
        scale = env_scale if env_scale is not None else (manifest.env_scale if manifest else 1.0)
        rotation = (
            env_rotation_deg
            if env_rotation_deg is not None
            else (manifest.env_rotation_deg if manifest else 0.0)
        )
        scene.env = load_env(env_path, scale=scale, rotation_y_deg=rotation)
        scene.files.append(env_path)
    return scene, manifest
