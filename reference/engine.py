"""Mitsuba, the ground truth, behind the same replicate contract as every engine under test
(``mitsuba`` in the registry): replicates [first, stop) of a scene with Mitsuba's seeds.

The verdict reaches Mitsuba's replicates through the reference cache first
(reference.ground_truth); this engine renders what the cache lacks, on whichever worker a job
lands. It keeps the last few loaded Mitsuba scenes, so the ranges of one request (jobs, or one
replicate at a time for a progress bar) load and compile it once.
"""

from __future__ import annotations

import hashlib
import json
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from engines.contract import EngineConfig, ReplicateRange
from reference.ground_truth import load_reference_scene, render_replicate_range
from scenes.model import Scene
from scenes.settings import RenderSettings

SEED_STREAM = "mitsuba"
SCENES_KEPT = 2  # a verdict renders one or two scenes' references at a time


def _digests(files: list[Path]) -> tuple[str, ...]:
    return tuple(hashlib.sha256(Path(f).read_bytes()).hexdigest() for f in files)


@dataclass
class _Loaded:
    """A scene file as loaded, with the digests of every file it read (scene.files): kept only
    while they still read the same, so a rewritten file is loaded again."""

    digests: tuple[str, ...]
    scene: Scene
    mi_scene: Any


@dataclass
class MitsubaEngine:
    config: EngineConfig = field(default_factory=EngineConfig)
    name: str = "mitsuba"
    seed_stream: str = SEED_STREAM
    _loaded: OrderedDict[tuple[str, str], _Loaded] = field(default_factory=OrderedDict)

    def unsupported(self, scene_path: Path, scene: Scene) -> str | None:
        return None  # the exporter refuses what it cannot express, naming the feature

    def provenance(self) -> str:
        from reference.mitsuba_env import init_mitsuba

        variant = init_mitsuba()
        import mitsuba as mi

        return f"{mi.__version__} {variant}"

    def render_range(self, scene_path: Path, settings: RenderSettings, first: int,
                     stop: int) -> ReplicateRange:
        loaded = self._load(Path(scene_path), settings)
        images, seeds, seconds = render_replicate_range(loaded.scene, settings, first, stop,
                                                        mi_scene=loaded.mi_scene)
        return ReplicateRange(seeds, np.stack(images), seconds, {})

    def _load(self, scene_path: Path, settings: RenderSettings) -> _Loaded:
        """The request's Mitsuba scene, loaded again unless a kept one's files are unchanged
        (rendering never changes a loaded scene: one range renders all its replicates on one)."""
        from scenes import load_scene

        key = (str(scene_path.resolve()), json.dumps(settings.to_json(), sort_keys=True))
        kept = self._loaded.get(key)
        if kept is not None:
            try:
                fresh = _digests(kept.scene.files) == kept.digests
            except OSError:
                fresh = False
            if fresh:
                self._loaded.move_to_end(key)
                return kept
        scene, _ = load_scene(scene_path)
        loaded = _Loaded(_digests(scene.files), scene, load_reference_scene(scene, settings))
        self._loaded[key] = loaded
        self._loaded.move_to_end(key)
        while len(self._loaded) > SCENES_KEPT:
            self._loaded.popitem(last=False)
        return loaded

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
