"""Pieces the commands share: exit codes, scene options, scene + settings resolution from a
manifest and flags, JSON output, optional dependencies."""

from __future__ import annotations

import argparse
import importlib
import json
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from scenes import Manifest, Scene, load_scene
from scenes.errors import InputError
from scenes.settings import RenderSettings

EXIT_BAD_INPUT = 2
EXIT_CANNOT_RUN = 3  # no usable Vulkan device, a missing validation layer or Python package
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
    p.add_argument("--env", type=Path, help="lat-long environment map (.exr or .hdr)")
    p.add_argument("--width", type=int, help="image width (default: manifest, else 256)")
    p.add_argument("--height", type=int, help="image height (default: manifest, else 256)")
    p.add_argument("--max-bounces", type=int, help="surface vertices that gather light (default 8)")
    p.add_argument(
        "--seed", type=int, default=0, help="render seed (replicates use distinct seeds)"
    )
    p.add_argument("--strict", action="store_true", help="unsupported glTF features are errors")


def write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")

MAX_SIDE = 16384
MAX_SPP = 1 << 24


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
    scene, manifest = load_scene(args.scene, env=args.env, strict=getattr(args, "strict", False))
    m = manifest
    width = _pick(args.width, m.width if m else None, 256)
    height = _pick(args.height, m.height if m else None, 256)
    spp = _pick(spp, m.spp if m else None, 64)
    bounces = _pick(args.max_bounces, m.max_bounces if m else None, 8)
    for name, value, hi in (
        ("width", width, MAX_SIDE),
        ("height", height, MAX_SIDE),
        ("spp", spp, MAX_SPP),
        ("max-bounces", bounces, 64),
    ):
        low = 0 if name == "max-bounces" else 1
        if not low <= value <= hi:
            raise InputError(args.scene, f"--{name} {value} is outside {low}..{hi}")
    if args.seed < 0 or args.seed >= 2**32:
        raise InputError(args.scene, f"--seed {args.seed} is outside 0..2^32-1")
    settings = RenderSettings(
        width=width,
        height=height,
        spp=spp,
        max_bounces=bounces,
        seed=args.seed,
        directional_lights=m.directional_lights if m else None,
    )
    return LoadedScene(scene, manifest, settings)
