"""One unit of the verdict's work and what it returns: a replicate range of one scene on one
engine. A job is plain data (it pickles to any worker); ``run_job`` renders it in the process
it lands in through the engine the job names (engines.registry), which keeps what is expensive to
make (a Vulkan context, compiled pipelines, Mitsuba scenes) across the jobs it is given.

Replicate k renders with ``replicate_seed(master, k, engine.seed_stream)``, whatever else is
rendered where, so a range rendered on any worker is bit for bit the replicates the sequential
loop renders on the same device type.
"""

from __future__ import annotations

import hashlib
import os
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from engines.contract import EngineConfig
from engines.registry import make_engine
from oracle.executor.provenance import Provenance, check, local
from scenes.settings import RenderSettings

SIDES = ("vulkan", "mitsuba")  # the side under test, the ground truth
# The engine a side renders with when a job names none: the built-in pass, Mitsuba.
DEFAULT_ENGINES = {"vulkan": "vpt", "mitsuba": "mitsuba"}


@dataclass(frozen=True)
class ReplicateJob:
    scene: str  # manifest or glTF path, as resolved by the coordinator
    side: str  # "vulkan" (the engine under test) or "mitsuba" (the ground truth)
    settings: RenderSettings  # its seed is the request's master seed
    first: int  # replicate indices [first, stop)
    stop: int
    provenance: Provenance  # the coordinator's: a worker with another refuses the job
    config: EngineConfig = field(default_factory=EngineConfig)
    label: str = ""  # for progress and messages, e.g. "cornell look 2"
    engine: str = ""  # the engine spec ("vpt", "files:DIR", ...); "" is the side's default

    def __post_init__(self) -> None:
        if self.side not in SIDES:
            raise ValueError(f"side must be one of {SIDES}")
        if not 0 <= self.first < self.stop:
            raise ValueError(f"empty replicate range [{self.first}, {self.stop})")

    @property
    def engine_spec(self) -> str:
        return self.engine or DEFAULT_ENGINES[self.side]

    @property
    def mitsuba_variant(self) -> str:
        """The variant the coordinator's provenance names ("" on the side under test)."""
        parts = self.provenance.mitsuba.split()
        return parts[1] if self.side == "mitsuba" and len(parts) == 2 else ""

    @property
    def needs_gpu(self) -> bool:
        """Runs only where a worker advertises the resource ``GPU``: an engine on the NVIDIA
        driver, or Mitsuba's CUDA variant."""
        if self.side == "vulkan":
            return self.config.device == "gpu"
        return self.mitsuba_variant.startswith("cuda")

    @property
    def key(self) -> str:
        """Stable and unique per job of a run: the executor's task name."""
        name = Path(self.scene).stem
        digest = hashlib.sha256(repr(self).encode()).hexdigest()[:10]
        return f"{name}-{self.side}-{self.first}-{self.stop}-{digest}"


@dataclass
class ReplicateBatch:
    """The replicates of one job, as the engine made them (the pass's float32 accumulations,
    Mitsuba's float64 means): the coordinator stacks them exactly as the one-process loop does."""

    job: ReplicateJob
    seeds: list[int]
    images: np.ndarray  # (n, H, W, 3)
    seconds: list[float]
    counters: dict[str, float]  # the engine's (the pass: RenderStats' fields); job_seconds
    provenance: Provenance  # the worker's
    worker: str  # host:pid


def _worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def seed_context(device: str, context) -> None:
    """Use an already open Vulkan context for ``device`` in this process (the local executor's
    caller has one)."""
    from vulkan_pt.engine import use_context

    use_context(device, context)


def run_job(job: ReplicateJob) -> ReplicateBatch:
    """Render one job here; refuses it (ProvenanceMismatchError, one line) if this process differs
    from what the coordinator runs."""
    if job.mitsuba_variant:  # a fresh worker takes the coordinator's variant (cuda_ad_rgb on GPU)
        from reference.mitsuba_env import init_mitsuba

        init_mitsuba(job.mitsuba_variant)
    engine = make_engine(job.engine_spec, job.config)
    line = engine.provenance() if job.side == "vulkan" else ""
    mine = local(vulkan_driver=line, mitsuba=job.side == "mitsuba")
    check(job.provenance, mine, _worker_name())
    t0 = time.perf_counter()
    rendered = engine.render_range(Path(job.scene), job.settings, job.first, job.stop)
    counters = dict(rendered.counters)
    counters["job_seconds"] = time.perf_counter() - t0
    return ReplicateBatch(job, list(rendered.seeds), np.asarray(rendered.images),
                          list(rendered.seconds), counters, mine, _worker_name())
