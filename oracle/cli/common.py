"""Pieces the commands share: exit codes, scene options, scene + settings resolution from a
manifest and flags, JSON output, optional dependencies, the replicate executor's options."""

from __future__ import annotations

import argparse
import importlib
import json
import re
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from scenes import CORPUS_DIR, Manifest, Scene, load_scene
from scenes.errors import InputError
from scenes.settings import (
    CLI_OPTIONS,
    DEFAULT_HEIGHT,
    DEFAULT_MAX_BOUNCES,
    DEFAULT_WIDTH,
    RenderSettings,
    resolve_settings,
)
from vpt_common.atomic_write import write_text_atomic
from vulkan_pt.shader_compiler import check_shader_dir as _check_shader_dir

EXIT_BAD_INPUT = 2
EXIT_CANNOT_RUN = 3  # no usable Vulkan device, a missing validation layer or Python package
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what shells report for Ctrl-C
DEFAULT_SCENE = CORPUS_DIR / "default.json"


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


def add_scene_options(p: argparse.ArgumentParser, *, seed_help: str) -> None:
    """Options every command that renders a scene shares (both renderers take them).
    ``seed_help`` says what this command's ``--seed`` seeds: one render, or the master seed its
    replicates' seeds derive from (docs/design.md, "What --seed seeds")."""
    p.add_argument("scene", type=Path, help="glTF 2.0 file (.gltf/.glb) or a scenes/ manifest")
    p.add_argument("--env", type=Path,
                   help="lat-long environment map (.exr or .hdr), or constant[:R[,G,B]] for a "
                        "uniform one (the default, radiance 1, for a scene without any light)")
    add_camera_option(p)
    p.add_argument("--width", type=int,
                   help=f"image width (default: manifest, else {DEFAULT_WIDTH})")
    p.add_argument("--height", type=int,
                   help=f"image height (default: manifest, else {DEFAULT_HEIGHT})")
    p.add_argument("--max-bounces", type=int,
                   help="surface vertices that gather light (default: manifest, else "
                        f"{DEFAULT_MAX_BOUNCES})")
    p.add_argument("--seed", type=int, default=0, help=seed_help)
    p.add_argument("--strict", action="store_true", help="unsupported glTF features are errors")


MAX_WORKERS = 256
# tcp://, tls:// or no scheme; a host name, IPv4 or [IPv6]; a port
_ADDRESS = re.compile(r"^(?:(?:tcp|tls)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):\d{1,5}$")
_opened: list[Any] = []  # executors this process started or connected, closed by close_executors


def add_executor_options(p: argparse.ArgumentParser) -> None:
    """``--cluster ADDRESS`` / ``--workers N``: where the verdict's replicates render (the
    same images and verdicts either way; docs/distributed.md)."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--cluster", metavar="ADDRESS",
                   help="render the replicates on the Dask cluster whose scheduler is at "
                        "ADDRESS (e.g. tcp://10.0.0.5:8786, from `dask scheduler`; its workers "
                        "run this checkout and see the scene files at the same paths)")
    g.add_argument("--workers", type=int, metavar="N",
                   help=f"start a local Dask cluster of N worker processes (1-{MAX_WORKERS}) "
                        "for the replicates")


def check_executor_options(args: argparse.Namespace) -> None:
    workers, address = getattr(args, "workers", None), getattr(args, "cluster", None)
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise InputError(None, f"--workers {workers}: must be in [1, {MAX_WORKERS}]")
    if address is not None and not _ADDRESS.match(address):
        raise InputError(None, f"--cluster {address!r}: not a scheduler address "
                               "(HOST:PORT or tcp://HOST:PORT)")


def open_executor(args: argparse.Namespace, context: Any = None,
                  device: str = "lavapipe") -> Any:
    """The executor the options name, or None (this process); closed by close_executors. An
    address nobody answers at is bad input."""
    check_executor_options(args)
    address, workers = getattr(args, "cluster", None), getattr(args, "workers", None)
    if address is None and workers is None:
        return None
    require("distributed", "--cluster / --workers")
    from oracle.executor.executors import make_executor

    try:
        executor = make_executor(address, workers, context=context, device=device)
    except ConnectionError as exc:
        raise InputError(None, f"--cluster {address}: {exc}") from None
    _opened.append(executor)
    return executor


def executor_args(args: argparse.Namespace, executor: Any) -> list[str]:
    """The options that send a sub-command's replicates to the same executor (report's steps):
    the address of the cluster given or started, none for this process."""
    if executor is None:
        return []
    return ["--cluster", executor.address]


def close_executors(keep: int = 0) -> None:
    """Close the executors opened since the first ``keep`` (all by default)."""
    while len(_opened) > keep:
        _opened.pop().close()


def executors_opened() -> int:
    return len(_opened)


def check_shader_dir(path: Path | None) -> None:
    """``--shader-dir``, when given, must be a shader directory (vulkan_pt.shader_compiler's
    one rule): refused before any device opens."""
    if path is not None:
        _check_shader_dir(path, "--shader-dir")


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


def resolve(args: argparse.Namespace, spp: int | None = None) -> LoadedScene:
    """The scene, and its settings by scenes.settings.resolve_settings: flags override the
    manifest's values, which override the defaults. Absurd values are input errors naming the
    option."""
    scene, manifest = load_scene(args.scene, env=args.env, strict=getattr(args, "strict", False),
                                 camera=args.camera)
    settings = resolve_settings(manifest, width=args.width, height=args.height, spp=spp,
                                max_bounces=args.max_bounces, seed=args.seed,
                                subject=args.scene, names=CLI_OPTIONS)
    return LoadedScene(scene, manifest, settings)
