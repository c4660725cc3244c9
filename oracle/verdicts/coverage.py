"""The coverage table of the validate corpus: scenes/coverage.py's detectors, fed the
specialization constants the Vulkan pass compiles under `vpt validate`'s settings."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from oracle.verdicts.validate import MASTER_SEED, corpus
from scenes.coverage import SceneFacts, scene_facts
from scenes.manifest import Manifest
from scenes.model import Scene
from scenes.settings import RenderSettings


def validate_spec(scene: Scene, manifest: Manifest) -> dict[str, bool]:
    """The constants under validate's settings: plan_scene's RenderSettings from the budget and
    the manifest, PassOptions' default (Sobol) sampler, and no aux writes (replicates never
    write the aux images: vulkan_pt.replicates)."""
    from vulkan_pt.renderer import PassOptions
    from vulkan_pt.specialization import specialization

    b = manifest.validate
    settings = RenderSettings(width=b.width if b else 64, height=b.height if b else 64,
                              spp=b.spp if b else 32, max_bounces=manifest.max_bounces,
                              seed=MASTER_SEED, directional_lights=manifest.directional_lights)
    return specialization(scene, settings, PassOptions(aux=False))


def collect(paths: Sequence[Path] | None = None) -> list[SceneFacts]:
    """Facts of every scene of ``paths`` (default: the validate corpus)."""
    return [scene_facts(p, validate_spec) for p in (corpus() if paths is None else paths)]
