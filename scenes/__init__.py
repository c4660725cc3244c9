"""Scene loading: glTF files or scene manifests, plus an optional environment map."""

from __future__ import annotations

import warnings
from pathlib import Path

from scenes.auto_camera import auto_camera, describe, look_at_camera
from scenes.default_light import constant_env, has_light, is_constant_spec
from scenes.env_io import load_env, read_env
from scenes.errors import InputError, SceneNotice
from scenes.gltf_loader import load_gltf
from scenes.manifest import LookAt, Manifest, load_manifest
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

# The corpus (manifests and their glTF / bin / png / exr files) ships inside this package: found
# next to this file in a checkout and in an installed wheel alike.
CORPUS_DIR = Path(__file__).resolve().parent

__all__ = [
    "CORPUS_DIR",
    "AlphaMode",
    "Camera",
    "DirectionalLight",
    "EnvMap",
    "Instance",
    "Manifest",
    "Material",
    "Mesh",
    "Scene",
    "SceneNotice",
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
    env: Path | str | None = None,
    strict: bool = False,
    *,
    env_scale: float | None = None,
    env_rotation_deg: float | None = None,
    camera: str | None = None,
    default_light: bool = True,
) -> tuple[Scene, Manifest | None]:
    """Load a .gltf / .glb, or a .json manifest and the glTF it names.

    ``env`` overrides the manifest's env map file (``"constant[:R[,G,B]]"``: a uniform one);
    ``env_scale`` / ``env_rotation_deg`` override the manifest's values (defaults 1 and 0
    without a manifest). ``camera`` overrides the manifest's choice: ``"auto"``, a glTF camera
    index or name (see load_gltf). A scene without a camera is framed automatically and a scene
    without any light gets ``constant`` (unless ``default_light`` is off), each with a
    ``SceneNotice`` warning saying what was assumed.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "scene file not found")
    suffix = path.suffix.lower()
    manifest: Manifest | None = None
    if suffix == ".json":
        manifest = load_manifest(path)
    elif suffix not in (".gltf", ".glb"):
        raise InputError(path, f"unknown scene type {suffix!r} (expected .gltf, .glb or .json)")
    choice = camera if camera is not None else (manifest.camera if manifest else None)
    look_at = choice if isinstance(choice, LookAt) else None
    selector = "auto" if look_at is not None else choice
    gltf = manifest.gltf if manifest else path
    scene = load_gltf(gltf, strict=strict, camera=selector)  # type: ignore[arg-type]
    if manifest is not None:
        scene.files.insert(0, path)
    if look_at is not None:
        scene.camera = look_at_camera(look_at.eye, look_at.target, look_at.up, look_at.yfov,
                                      look_at.znear, path)
    elif scene.camera is None:
        scene.camera = auto_camera(scene)
        if selector != "auto":
            _notice(f"{scene.source}: no camera; framing the scene from +Z (--camera auto): "
                    f"{describe(scene.camera)}")

    env_path = env if env is not None else (manifest.env if manifest else None)
    if env_path is not None and is_constant_spec(env_path):
        scene.env = constant_env(str(env_path))
    elif env_path is not None:
        env_path = Path(env_path)
        scale = env_scale if env_scale is not None else (manifest.env_scale if manifest else 1.0)
        rotation = (
            env_rotation_deg
            if env_rotation_deg is not None
            else (manifest.env_rotation_deg if manifest else 0.0)
        )
        scene.env = load_env(env_path, scale=scale, rotation_y_deg=rotation)
        scene.files.append(env_path)
    if default_light and not has_light(scene):
        scene.env = constant_env("constant")
        _notice(f"{scene.source}: no light source (no environment, emissive material or "
                "directional light); lighting it with a uniform white environment of radiance 1 "
                "(--env constant:1)")
    return scene, manifest


def _notice(message: str) -> None:
    warnings.warn(message, SceneNotice, stacklevel=3)
