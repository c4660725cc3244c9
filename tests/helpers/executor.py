"""Test doubles for the replicate executor: task functions a Dask worker calls in place of
run_job (they die or hang on their first call, or report where they ran), and a corpus scene
shrunk to a budget a test can render in seconds."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

from oracle.executor.jobs import ReplicateBatch, ReplicateJob, run_job
from oracle.executor.provenance import Provenance
from tests.helpers.paths import SCENES

# The first call of a once-task claims this file (O_EXCL, so exactly one call in the cluster).
MARKER_ENV = "VPT_TEST_EXECUTOR_MARKER"
TINY_BUDGET = {"width": 16, "height": 16, "spp": 8, "replicates": 8, "reference_spp": 16,
               "reference_replicates": 8}


def small_manifest(directory: Path, scene: str = "two_suns", **budget: int) -> Path:
    """A copy of a corpus manifest (its glTF by absolute path) with a tiny validate budget."""
    src = SCENES / f"{scene}.json"
    m = json.loads(src.read_text())
    m["gltf"] = str(src.parent / m["gltf"])
    m["validate"] = {**TINY_BUDGET, **budget}
    path = Path(directory) / f"{scene}.json"
    path.write_text(json.dumps(m))
    return path


def _first_call(marker: str) -> bool:
    try:
        os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        return True
    except FileExistsError:
        return False


def die_once(job: ReplicateJob) -> ReplicateBatch:
    """The worker process exits mid-job, once in the whole cluster (a killed worker)."""
    if job.side == "vulkan" and _first_call(os.environ[MARKER_ENV]):
        os._exit(17)
    return run_job(job)


def hang_once(job: ReplicateJob) -> ReplicateBatch:
    """The first Vulkan job hangs (far past any job timeout); the others render."""
    if job.side == "vulkan" and _first_call(os.environ[MARKER_ENV]):
        time.sleep(3600)
    return run_job(job)


def where(job: ReplicateJob) -> ReplicateBatch:
    """Renders nothing: says which worker took the job (placement tests)."""
    from distributed import get_worker

    n = job.stop - job.first
    return ReplicateBatch(job, list(range(job.first, job.stop)), np.zeros((n, 1, 1, 3)),
                          [0.0] * n, {}, Provenance("test"), get_worker().name)


def foreign_project(dask_worker=None) -> None:
    """On a worker: pretend it was built from other sources (another project digest)."""
    import oracle.executor.provenance as provenance

    provenance.project_version = lambda: "0.0.0+another-build"
