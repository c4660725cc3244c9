"""Pieces the commands share: exit codes, scene options, scene + settings resolution from a
manifest and flags, JSON output, optional dependencies."""

from __future__ import annotations

import argparse
import importlib
import json
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from oracle.atomic_write import write_text_atomic
from oracle.cli.limits import MAX_BOUNCES, MAX_SEED, MAX_SPP, check_image_size, check_int
from scenes import Manifest, Scene, load_scene
from scenes.errors import InputError
from scenes.settings import RenderSettings

EXIT_BAD_INPUT = 2
EXIT_CANNOT_RUN = 3  # no usable Vulkan device, a missing validation layer or Python package
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what shells report for Ctrl-C
DEFAULT_SCENE = Path(__file__).resolve().parents[2] / "scenes" / "default.json"


class MissingDependencyError(Exception):
    """An optional package a command needs is not installed: exit code 3 with what to install."""


def require(module: str, purpose: str) -> ModuleType:
    """Import ``module`` or raise MissingDependencyError naming the package and what needs it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f"{purpose} needs the Python package {module.split('.')[0]!r} ({exc}); "
            "install it with `make build` or pip"
        ) from exc


def add_scene_options(p: argparse.ArgumentParser) -> None:
    """Options every command that renders a scene shares (both renderers take them)."""
    p.add_argument("scene", type=Path, help="glTF 2.0 file (.gltf/.glb) or a scenes/ manifest")
    p.add_argument("--env", type=Path,
                   help="lat-long environment map (.exr or .hdr), or constant[:R[,G,B]] for a "
                        "uniform one (the default, radiance 1, for a scene without any light)")
    add_camera_option(p)
    p.add_argument("--width", type=int, help="image width (default: manifest, else 256)")
    p.add_argument("--height", type=int, help="image height (default: manifest, else 256)")
    p.add_argument("--max-bounces", type=int, help="surface vertices that gather light (default 8)")
    p.add_argument(
        "--seed", type=int, default=0, help="render seed (replicates use distinct seeds)"
    )
    p.add_argument("--strict", action="store_true", help="unsupported glTF features are errors")


def check_shader_dir(path: Path | None) -> None:
    """``--shader-dir``, when given, must be a folder: refused before any device opens."""
    if path is not None and not path.is_dir():
        raise InputError(path, "--shader-dir is not a folder")


def add_camera_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--camera", metavar="auto|INDEX|NAME",
                   help="auto: frame the scene's bounds from +Z; INDEX / NAME: that glTF camera "
                        "(default: the manifest's, else the file's first, else auto)")


def write_json(path: Path, data: dict | list) -> None:
    """Pretty JSON, written atomically (a temporary name, then a rename)."""
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


@dataclass
class LoadedScene:
    scene: Scene
    manifest: Manifest | None
    settings: RenderSettings


def _pick(flag, manifest_value, default):
    if flag is not None:
        return flag
    return manifest_value if manifest_value is not None else default


def resolve(args: argparse.Namespace, spp: int | None = None) -> LoadedScene:
    """Manifest values are defaults; flags override them. Absurd values are input errors."""
    scene, manifest = load_scene(args.scene, env=args.env, strict=getattr(args, "strict", False),
                                 camera=args.camera)
    m = manifest
    width = _pick(args.width, m.width if m else None, 256)
    height = _pick(args.height, m.height if m else None, 256)
    spp = _pick(spp, m.spp if m else None, 64)
    bounces = _pick(args.max_bounces, m.max_bounces if m else None, 8)
    check_image_size(width, height, args.scene)
    check_int("--spp", spp, 1, MAX_SPP, args.scene)
    check_int("--max-bounces", bounces, 0, MAX_BOUNCES, args.scene)
    check_int("--seed", args.seed, 0, MAX_SEED, args.scene)
    settings = RenderSettings(
        width=width,
        height=height,
        spp=spp,
        max_bounces=bounces,
        seed=args.seed,
        directional_lights=m.directional_lights if m else None,
    )
    return LoadedScene(scene, manifest, settings)
