"""Pieces the commands share: scene + settings resolution from a manifest and flags."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from vulkan_pt.errors import InputError
from vulkan_pt.scene import Manifest, Scene, load_scene
from vulkan_pt.scene.settings import RenderSettings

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
