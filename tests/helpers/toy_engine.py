"""A third-party engine as a package beside the oracle would ship one: the built-in pass with every
replicate scaled by ``1 + bias`` (``--engine toy:BIAS``), registered through an entry point the
tests add, so the seam is exercised exactly as an installed package uses it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from engines.contract import EngineConfig, ReplicateRange
from scenes.model import Scene
from scenes.settings import RenderSettings
from vulkan_pt.engine import VptEngine


@dataclass
class ScaledEngine:
    """Delegates to the built-in pass; a bias of 0 is the pass itself."""

    inner: VptEngine
    bias: float
    name: str = "toy"
    seed_stream: str = "vulkan"

    def unsupported(self, scene_path: Path, scene: Scene) -> str | None:
        return "the toy engine renders no directional light" if scene.lights else None

    def provenance(self) -> str:
        return f"toy {self.bias} on {self.inner.provenance()}"

    def render_range(self, scene_path: Path, settings: RenderSettings, first: int,
                     stop: int) -> ReplicateRange:
        r = self.inner.render_range(scene_path, settings, first, stop)
        return ReplicateRange(r.seeds, np.asarray(r.images) * (1.0 + self.bias), r.seconds,
                              r.counters)

    def surface_mask(self, scene_path: Path, scene: Scene,
                     settings: RenderSettings) -> np.ndarray | None:
        return None

    def info(self, counters: dict[str, float]) -> dict[str, Any]:
        return {"bias": self.bias}

    def shader_hooks(self) -> None:
        return None


def make(argument: str | None, config: EngineConfig) -> ScaledEngine:
    return ScaledEngine(VptEngine(config), float(argument or 0.0))
