"""Jobs go where they can run: a cluster started the documented way (`dask scheduler`, `dask
worker --resources GPU=1`) on loopback, one worker advertising a (fake) GPU and one not. Jobs
that need the GPU (the pass on --device gpu, Mitsuba's CUDA variant) land only on the GPU
worker; the others anywhere; a cluster without a GPU worker refuses GPU jobs with one line.
The task reports the worker instead of rendering: there is no GPU here."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest

from engines.contract import EngineConfig
from oracle.executor.executors import DaskExecutor, JobError
from oracle.executor.jobs import ReplicateJob
from oracle.executor.provenance import Provenance
from scenes.settings import RenderSettings
from tests.helpers.executor import where
from tests.helpers.paths import REPO, SCENES

DASK = Path(sys.executable).with_name("dask")
JOB = ReplicateJob(str(SCENES / "two_suns.json"), "vulkan",
                   RenderSettings(width=8, height=8, spp=1), 0, 1, Provenance("test"))


def _start(args: list[str], log: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO)}  # the task function lives in tests.helpers
    return subprocess.Popen([str(DASK), *args], cwd=REPO, env=env, stdout=log.open("w"),
                            stderr=subprocess.STDOUT)


@pytest.fixture
def cluster(tmp_path):
    """(scheduler address, start a worker) of a loopback cluster, torn down after the test."""
    file = tmp_path / "scheduler.json"
    procs = [_start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(file)], tmp_path / "scheduler.log")]

    def worker(name: str, *extra: str) -> None:
        procs.append(_start(["worker", "--scheduler-file", str(file), "--nthreads", "1",
                             "--no-dashboard", "--name", name, *extra],
                            tmp_path / f"{name}.log"))

    deadline = time.monotonic() + 60
    while not file.exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert file.exists(), (tmp_path / "scheduler.log").read_text()
    import json

    yield json.loads(file.read_text())["address"], worker
    for p in reversed(procs):
        p.terminate()
    for p in procs:
        p.wait(timeout=30)


def _wait_workers(ex: DaskExecutor, n: int) -> None:
    ex.client.wait_for_workers(n, timeout=60)


def test_gpu_jobs_go_only_to_the_worker_that_advertises_a_gpu(cluster):
    address, worker = cluster
    worker("cpu0")
    worker("gpu0", "--resources", "GPU=1")
    ex = DaskExecutor(address, task=where)
    try:
        _wait_workers(ex, 2)
        gpu = [replace(JOB, first=k, stop=k + 1, config=EngineConfig(device="gpu"))
               for k in range(8)]
        cuda = [replace(JOB, side="mitsuba", first=k, stop=k + 1,
                        provenance=Provenance("test", mitsuba="3.9.1 cuda_ad_rgb"))
                for k in range(4)]
        cpu = [replace(JOB, first=k, stop=k + 1) for k in range(8, 24)]
        assert all(j.needs_gpu for j in gpu + cuda) and not any(j.needs_gpu for j in cpu)
        ex.submit(gpu + cuda + cpu)
        ran = {b.job: b.worker for b in ex.results()}
    finally:
        ex.close()
    assert len(ran) == len(gpu) + len(cuda) + len(cpu)
    assert {ran[j] for j in gpu + cuda} == {"gpu0"}
    # the CPU jobs are not held back for the GPU worker: both take them
    assert {ran[j] for j in cpu} <= {"cpu0", "gpu0"} and "cpu0" in {ran[j] for j in cpu}


def test_gpu_jobs_without_a_gpu_worker_are_refused_with_one_line(cluster):
    address, worker = cluster
    worker("cpu0")
    ex = DaskExecutor(address, task=where)
    try:
        _wait_workers(ex, 1)
        with pytest.raises(JobError) as info:
            ex.submit([replace(JOB, config=EngineConfig(device="gpu"))])
    finally:
        ex.close()
    assert "\n" not in str(info.value) and "--resources GPU=1" in str(info.value)
