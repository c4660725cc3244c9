"""Replicate batches back into the one result type: stacked in replicate order and reduced by the
same code the one-process loops use, so the moments (and every statistic after them) are bit
for bit those of a run without an executor."""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from engines.contract import EngineConfig, invalid_samples, sum_counters
from engines.registry import make_engine
from engines.replicates import ReplicateResult
from oracle.executor.jobs import ReplicateBatch, ReplicateJob
from oracle.executor.provenance import Provenance
from scenes.settings import RenderSettings


def split(scene: Path, side: str, settings: RenderSettings, first: int, stop: int,
          chunk: int, provenance: Provenance, config: EngineConfig | None = None,
          label: str = "", engine: str = "") -> list[ReplicateJob]:
    """Replicates [first, stop) as jobs of at most ``chunk`` replicates each."""
    return [
        ReplicateJob(str(scene), side, settings, a, min(a + chunk, stop), provenance,
                     config or EngineConfig(), label, engine)
        for a in range(first, stop, max(1, chunk))
    ]


def ordered(batches: Iterable[ReplicateBatch]) -> list[ReplicateBatch]:
    """The batches in replicate order, refused unless they tile [0, n)."""
    out = sorted(batches, key=lambda b: b.job.first)
    for prev, nxt in itertools.pairwise(out):
        if prev.job.stop != nxt.job.first:
            raise ValueError(f"replicate batches do not tile: [{prev.job.first}, "
                             f"{prev.job.stop}) then [{nxt.job.first}, {nxt.job.stop})")
    if out and out[0].job.first != 0:
        raise ValueError("replicate batches do not start at replicate 0")
    return out


def assemble(batches: Iterable[ReplicateBatch], keep_images: bool = True) -> ReplicateResult:
    """One side's ReplicateResult from its batches (any order, contiguous from replicate 0)."""
    out = ordered(batches)
    if not out:
        raise ValueError("no replicate batches")
    side = out[0].job.side
    settings = out[0].job.settings
    images = [np.asarray(img, dtype=np.float64) for b in out for img in b.images]
    seeds = [s for b in out for s in b.seeds]
    seconds = [t for b in out for t in b.seconds]
    info: dict = {"workers": sorted({b.worker for b in out}),
                  "provenance": out[0].provenance.__dict__}
    counters = sum_counters([b.counters for b in out])
    info.update(make_engine(out[0].job.engine_spec, out[0].job.config).info(counters))
    if side != "vulkan":
        info["settings"] = settings.to_json()
    invalid = invalid_samples(counters)
    return ReplicateResult.from_images(side, images, seeds, settings.spp, seconds, info=info,
                                       keep_images=keep_images, invalid_samples=invalid)
