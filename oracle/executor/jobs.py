"""One unit of the verdict's work and what it returns: a replicate range of one scene on one
renderer. A job is plain data (it pickles to any worker); ``run_job`` renders it in the process
it lands in, keeping the Vulkan context, compiled pipelines and Mitsuba scenes of earlier jobs.

Replicate k renders with ``replicate_seed(master, k, renderer)`` and — on the Vulkan side — from
the frame seed the one-process loop would have reached (``k * spp``), so a range rendered on any
worker is bit for bit the replicates the sequential loop renders on the same device type.
"""

from __future__ import annotations

import hashlib
import os
import socket
import time
from collections import OrderedDict
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from engines.replicates import replicate_seed
from oracle.executor.provenance import Provenance, check, local
from scenes import load_scene
from scenes.settings import RenderSettings

SIDES = ("vulkan", "mitsuba")


@dataclass(frozen=True)
class PassConfig:
    """The Vulkan pass options a verdict varies (the rest are the pass's defaults)."""

    max_clamp: float = 0.0
    shader_dir: str | None = None
    device: str = "lavapipe"
    technique: str = "mis"
    sampler: str = "sobol"


@dataclass(frozen=True)
class ReplicateJob:
    scene: str  # manifest or glTF path, as resolved by the coordinator
    side: str  # "vulkan" or "mitsuba"
    settings: RenderSettings  # its seed is the request's master seed
    first: int  # replicate indices [first, stop)
    stop: int
    provenance: Provenance  # the coordinator's: a worker with another refuses the job
    config: PassConfig = field(default_factory=PassConfig)  # Vulkan side only
    label: str = ""  # for progress and messages, e.g. "cornell look 2"

    def __post_init__(self) -> None:
        if self.side not in SIDES:
            raise ValueError(f"side must be one of {SIDES}")
        if not 0 <= self.first < self.stop:
            raise ValueError(f"empty replicate range [{self.first}, {self.stop})")

    @property
    def mitsuba_variant(self) -> str:
        """The variant the coordinator's provenance names ("" on the Vulkan side)."""
        parts = self.provenance.mitsuba.split()
        return parts[1] if self.side == "mitsuba" and len(parts) == 2 else ""

    @property
    def needs_gpu(self) -> bool:
        """Runs only where a worker advertises the resource ``GPU``: the pass on the NVIDIA
        driver, or Mitsuba's CUDA variant."""
        if self.side == "vulkan":
            return self.config.device == "gpu"
        return self.mitsuba_variant.startswith("cuda")

    @property
    def key(self) -> str:
        """Stable and unique per job of a run: the engine's task name."""
        name = Path(self.scene).stem
        digest = hashlib.sha256(repr(self).encode()).hexdigest()[:10]
        return f"{name}-{self.side}-{self.first}-{self.stop}-{digest}"


@dataclass
class ReplicateBatch:
    """The replicates of one job, as the renderer made them (Vulkan float32 accumulations,
    Mitsuba float64 means): the coordinator stacks them exactly as the one-process loop does."""

    job: ReplicateJob
    seeds: list[int]
    images: np.ndarray  # (n, H, W, 3)
    seconds: list[float]
    counters: dict[str, float]  # Vulkan: RenderStats' fields; both: job_seconds
    provenance: Provenance  # the worker's
    worker: str  # host:pid


# -- the worker side ----------------------------------------------------------------------------
# One process keeps what is expensive to make (a Vulkan context per device, the last few passes of
# a scene, settings and shader directory) across the jobs it is given; a verdict renders one or
# two scenes at a time, so older passes are dropped rather than held for the whole run.
_cache: dict[Any, Any] = {}
_renderers: OrderedDict[Any, Any] = OrderedDict()
RENDERERS_KEPT = 2


def _worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def seed_context(device: str, context: Any) -> None:
    """Use an already open context for ``device`` in this process (the local engine's caller
    has one)."""
    _cache[("context", device)] = context


def _context(device: str):
    from vulkan_pt.renderer import open_context

    if ("context", device) not in _cache:
        _cache[("context", device)] = open_context(device)
    return _cache[("context", device)]


def _files_digest(*paths: str | None) -> str:
    """What the files say, not their names: a temporary shader directory's name may come back
    with other shaders in it (mutants), a scene file may be rewritten (stress cases)."""
    h = hashlib.sha256()
    for path in paths:
        if path is None:
            continue
        p = Path(path)
        for f in sorted(p.rglob("*")) if p.is_dir() else [p]:
            if f.is_file():
                h.update(f"{f.relative_to(p) if p.is_dir() else f.name}".encode())
                h.update(hashlib.sha256(f.read_bytes()).digest())
    return h.hexdigest()


def _renderer(job: ReplicateJob):
    from vulkan_pt.renderer import PassOptions, Renderer

    settings = job.settings
    key = (job.scene, tuple(sorted(replace(settings, seed=0).to_json().items())), job.config,
           _files_digest(job.scene, job.config.shader_dir))
    if key in _renderers:
        _renderers.move_to_end(key)
    else:
        scene, _ = load_scene(Path(job.scene))
        c = job.config
        options = PassOptions(max_clamp=c.max_clamp, shader_dir=c.shader_dir and Path(c.shader_dir),
                              device=c.device, technique=c.technique, sampler=c.sampler, aux=False)
        renderer = Renderer(scene, settings, options, context=_context(c.device))
        _renderers[key] = (renderer, renderer.frame_seed)
        while len(_renderers) > RENDERERS_KEPT:
            _renderers.popitem(last=False)
    return _renderers[key]


def _run_vulkan(job: ReplicateJob) -> tuple[list[int], list[np.ndarray], list[float], dict]:
    from vulkan_pt.renderer import RenderStats

    settings = job.settings
    renderer, first_frame = _renderer(job)
    seeds, images, seconds, total = [], [], [], RenderStats()
    for k in range(job.first, job.stop):
        seed = replicate_seed(settings.seed, k, "vulkan")
        renderer.apply_settings(replace(settings, seed=seed))
        renderer.reset()
        # where the one-process loop (one pass, K replicates in turn) starts replicate k
        renderer.frame_seed = (first_frame + k * settings.spp) % (1 << 32)
        stats = renderer.render(settings.spp)
        images.append(renderer.accumulation())
        seeds.append(seed)
        seconds.append(stats.seconds)
        total.add(asdict(stats))
    return seeds, images, seconds, asdict(total)


def _run_mitsuba(job: ReplicateJob) -> tuple[list[int], list[np.ndarray], list[float], dict]:
    from reference.ground_truth import render_replicate_range

    scene, _ = load_scene(Path(job.scene))
    images, seeds, seconds = render_replicate_range(scene, job.settings, job.first,
                                                    job.stop)
    return seeds, images, seconds, {}


def run_job(job: ReplicateJob) -> ReplicateBatch:
    """Render one job here; refuses it (ProvenanceMismatchError, one line) if this process differs
    from what the coordinator runs."""
    driver = _context(job.config.device).driver_name if job.side == "vulkan" else ""
    if job.mitsuba_variant:  # a fresh worker takes the coordinator's variant (cuda_ad_rgb on GPU)
        from reference.mitsuba_env import init_mitsuba

        init_mitsuba(job.mitsuba_variant)
    mine = local(vulkan_driver=driver, mitsuba=job.side == "mitsuba")
    check(job.provenance, mine, _worker_name())
    t0 = time.perf_counter()
    run = _run_vulkan if job.side == "vulkan" else _run_mitsuba
    seeds, images, seconds, counters = run(job)
    counters["job_seconds"] = time.perf_counter() - t0
    return ReplicateBatch(job, seeds, np.stack(images), seconds, counters, mine, _worker_name())
