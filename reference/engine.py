"""Mitsuba, the ground truth, behind the same replicate contract as every engine under test
(``mitsuba`` in the registry): replicates [first, stop) of a scene with Mitsuba's seeds.

The verdict reaches Mitsuba's replicates through the reference cache first
(reference.ground_truth); this engine renders what the cache lacks, on whichever worker a job
lands.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from engines.contract import EngineConfig, ReplicateRange
from reference.ground_truth import render_replicate_range
from scenes.model import Scene
from scenes.settings import RenderSettings

SEED_STREAM = "mitsuba"


@dataclass
class MitsubaEngine:
    config: EngineConfig = field(default_factory=EngineConfig)
    name: str = "mitsuba"
    seed_stream: str = SEED_STREAM

    def unsupported(self, scene_path: Path, scene: Scene) -> str | None:
        return None  # the exporter refuses what it cannot express, naming the feature

    def provenance(self) -> str:
        from reference.mitsuba_env import init_mitsuba

        variant = init_mitsuba()
        import mitsuba as mi

        return f"{mi.__version__} {variant}"

    def render_range(self, scene_path: Path, settings: RenderSettings, first: int,
                     stop: int) -> ReplicateRange:
        from scenes import load_scene

        scene, _ = load_scene(scene_path)
        images, seeds, seconds = render_replicate_range(scene, settings, first, stop)
        return ReplicateRange(seeds, np.stack(images), seconds, {})

    def surface_mask(self, scene_path: Path, scene: Scene,
                     settings: RenderSettings) -> np.ndarray | None:
        return None

    def info(self, counters: dict[str, float]) -> dict[str, Any]:
        return {}

    def shader_hooks(self) -> None:
        return None


def make(argument: str | None, config: EngineConfig) -> MitsubaEngine:
    """The entry point ``mitsuba`` (no argument)."""
    if argument:
        raise ValueError(f"engine 'mitsuba' takes no argument (got {argument!r})")
    return MitsubaEngine(config)
