"""The contract between an engine and the oracle: what an engine declares and renders.

An engine is any renderer the oracle can judge (the built-in pass, an external engine's shaders on
a host of its ABI, files another renderer wrote) or judge against (Mitsuba, the ground truth). It
says which scenes it cannot render and why (those are skipped with the reason, never judged),
renders replicates [first, stop) of a scene at a budget with the seeds the oracle hands it, and
may offer a surface mask for the image level's weights and shader-level hooks. The verdict needs
nothing else: docs/engines.md states the contract for someone writing an engine.

Seeds: replicate k of a request whose settings carry master seed s renders with
``engines.replicates.replicate_seed(s, k, engine.seed_stream)``; two replicates of one request
never share a seed, and the engine must make them independent draws (a fresh scramble, a fresh
random stream), or the verdict's level does not hold.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from engines.replicates import InvalidSamples, replicate_seed
from scenes.model import Scene
from scenes.settings import RenderSettings

# Counters an engine that counts invalid samples in its shaders reports under these keys.
INVALID_COUNTERS = ("nan_samples", "inf_samples", "negative_samples")


@dataclass(frozen=True)
class EngineConfig:
    """What a verdict asks of an engine besides the scene and the budget. Plain data: a job that
    carries it pickles to any worker. Options an engine does not have are refused by it
    (``Engine.unsupported_config``), never silently ignored."""

    max_clamp: float = 0.0  # firefly clamp; 0 (off) for every unbiasedness verdict
    shader_dir: str | None = None  # the built-in pass: a copy of its shaders to judge
    device: str = "lavapipe"  # "lavapipe" (CPU Vulkan) or "gpu"
    technique: str = "mis"  # the built-in pass's environment strategy
    sampler: str = "sobol"  # the built-in pass's sample generator


@dataclass
class ReplicateRange:
    """Replicates [first, stop) of one request as an engine rendered them."""

    seeds: list[int]
    images: np.ndarray  # (n, H, W, 3) linear radiance
    seconds: list[float]  # each replicate's sampling wall time
    counters: dict[str, float] = field(default_factory=dict)  # summed; INVALID_COUNTERS if counted


@dataclass(frozen=True)
class ShaderHooks:
    """The shader-level checks an engine offers on a directory of its shaders (optional). The
    checks themselves are the oracle's (oracle/shader_checks, the stress cases); what an engine
    offers is the machinery they run on: for the built-in pass, compute kernels over the very
    include functions its stages call (vulkan_pt/harness)."""

    check_dir: Callable[[Path], None]  # InputError unless the folder is such a directory
    battery: bool = False  # the oracle's shader battery runs on this engine's kernel harness
    stress_cases: bool = False  # the stress cases a shader change can break apply


@runtime_checkable
class Engine(Protocol):
    """One renderer behind the seam. ``name`` is its registry name ("vpt", "files", ...)."""

    name: str
    seed_stream: str  # engines.replicates.SEED_STRIDES key its replicate seeds are drawn with

    def unsupported(self, scene_path: Path, scene: Scene) -> str | None:
        """Why this engine cannot render the scene (a feature it lacks, files it lacks), or
        None. A scene with a reason is skipped, never judged."""
        ...

    def provenance(self) -> str:
        """What renders, in one line (a driver, a version, a digest of the files); a worker
        whose line differs from the coordinator's refuses the job."""
        ...

    def render_range(self, scene_path: Path, settings: RenderSettings, first: int,
                     stop: int) -> ReplicateRange:
        """Replicates [first, stop) of the scene file at ``settings`` (its seed is the request's
        master seed): replicate k with seed ``replicate_seed(settings.seed, k,
        self.seed_stream)``, each ``settings.spp`` samples per pixel, the firefly clamp as
        configured (off). The scene is named by its file, which the engine reads (with
        scenes.load_scene, or its own reader) in whatever process the range lands in."""
        ...

    def surface_mask(self, scene_path: Path, scene: Scene,
                     settings: RenderSettings) -> np.ndarray | None:
        """(H, W) bool: pixels whose camera ray hits a surface, for the image level's weights
        (``settings`` are the pilot's); None where the engine cannot say (every pixel counts)."""
        ...

    def info(self, counters: dict[str, float]) -> dict[str, Any]:
        """The JSON-ready ``info`` of a ReplicateResult from the summed counters."""
        ...

    def shader_hooks(self) -> ShaderHooks | None:
        ...


def request_seeds(settings: RenderSettings, first: int, stop: int, stream: str) -> list[int]:
    """The seeds of replicates [first, stop) of the request whose master seed ``settings``
    carries."""
    return [replicate_seed(settings.seed, k, stream) for k in range(first, stop)]


def invalid_samples(counters: dict[str, float]) -> InvalidSamples | None:
    """The invalid-sample counts an engine reported, None if it counts none."""
    if not any(k in counters for k in INVALID_COUNTERS):
        return None
    return InvalidSamples(*(int(counters.get(k, 0)) for k in INVALID_COUNTERS))


def sum_counters(parts: list[dict[str, float]]) -> dict[str, float]:
    """Counters of several ranges added key by key (numbers only)."""
    out: dict[str, float] = {}
    for part in parts:
        for key, value in part.items():
            out[key] = out.get(key, 0) + value
    return out
