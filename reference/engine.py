"""Mitsuba, the ground truth, behind the same replicate contract as every engine under test
(``mitsuba`` in the registry): replicates [first, stop) of a scene with Mitsuba's seeds.

The verdict reaches Mitsuba's replicates through the reference cache first
(reference.ground_truth); this engine renders what the cache lacks, on whichever worker a job
lands. A range that continues the one it just rendered (the same request, one replicate at a
time for a progress bar, or the next job) renders on the Mitsuba scene already loaded, so a
request loads and compiles once; any other range loads its scene anew, so what the exporter
makes of it now is what renders.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from engines.contract import EngineConfig, ReplicateRange
from reference.ground_truth import load_reference_scene, render_replicate_range
from scenes.model import Scene
from scenes.settings import RenderSettings

SEED_STREAM = "mitsuba"


def _digests(files: list[Path]) -> tuple[str, ...]:
    return tuple(hashlib.sha256(Path(f).read_bytes()).hexdigest() for f in files)


@dataclass
class _Loaded:
    """The request last rendered: its key, where its range stopped, the scene with the digests
    of every file it read (scene.files; a rewritten file is loaded again) and Mitsuba's scene."""

    key: tuple[str, str]
    stop: int
    digests: tuple[str, ...]
    scene: Scene
    mi_scene: Any


@dataclass
class MitsubaEngine:
    config: EngineConfig = field(default_factory=EngineConfig)
    name: str = "mitsuba"
    seed_stream: str = SEED_STREAM
    _last: _Loaded | None = None

    def unsupported(self, scene_path: Path, scene: Scene) -> str | None:
        return None  # the exporter refuses what it cannot express, naming the feature

    def provenance(self) -> str:
        from reference.mitsuba_env import init_mitsuba

        variant = init_mitsuba()
        import mitsuba as mi

        return f"{mi.__version__} {variant}"

    def render_range(self, scene_path: Path, settings: RenderSettings, first: int,
                     stop: int) -> ReplicateRange:
        loaded = self._load(Path(scene_path), settings, first)
        images, seeds, seconds = render_replicate_range(loaded.scene, settings, first, stop,
                                                        mi_scene=loaded.mi_scene)
        loaded.stop = stop
        return ReplicateRange(seeds, np.stack(images), seconds, {})

    def _load(self, scene_path: Path, settings: RenderSettings, first: int) -> _Loaded:
        """The request's Mitsuba scene: the one loaded last if this range continues its range
        and its files are unchanged (rendering never changes a loaded scene: one range renders
        all its replicates on one), else loaded anew."""
        from scenes import load_scene

        key = (str(scene_path.resolve()), json.dumps(settings.to_json(), sort_keys=True))
        last = self._last
        if last is not None and last.key == key and last.stop == first:
            try:
                if _digests(last.scene.files) == last.digests:
                    return last
            except OSError:
                pass  # a file gone: load_scene says what
        self._last = None  # never render a stale scene, even if loading fails
        scene, _ = load_scene(scene_path)
        self._last = _Loaded(key, first, _digests(scene.files), scene,
                             load_reference_scene(scene, settings))
        return self._last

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
