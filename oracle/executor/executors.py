"""Executors that run replicate jobs: in this process, one after the other (the default, what a
verdict did before there were executors), or on a Dask distributed cluster — one the user points
at (``--cluster ADDRESS``) or a local one started for the run (``--workers N``).

Both stream results back as jobs finish and can cancel jobs not yet finished (a scene whose
sequential verdict has failed). Faults on the cluster: a worker that dies mid-job is replaced and
its job rescheduled by the scheduler; one that hangs longer than ``job_timeout`` is restarted,
with the same effect; a worker whose provenance differs refuses its job, which ends the run
with that one line. Jobs that need a GPU ask for the resource ``GPU`` (workers started with
``--resources GPU=1`` advertise one); the rest run anywhere.

Progress: a watched executor in this process renders a job one replicate at a time and reports
each (replicate k depends only on k, so the batch is the same bit for bit); a cluster's workers
cannot call back, so there a job is reported when its batch arrives.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np

from engines.contract import sum_counters
from oracle.executor.jobs import ReplicateBatch, ReplicateJob, run_job, seed_context
from oracle.executor.provenance import ProvenanceMismatchError

CONNECT_TIMEOUT = 10  # seconds to reach a scheduler before --cluster is refused
POLL_SECONDS = 1.0  # how often the job timeout looks at what the workers are running
# Told (job, replicates of it finished so far) as a job renders: 0 when it starts, then each one.
Watcher = Callable[[ReplicateJob, int], None]


class JobError(RuntimeError):
    """A job failed on a worker (after the scheduler's own retries), or no worker can take it:
    one line naming it."""


class Executor(Protocol):
    @property
    def parallelism(self) -> int:
        """Jobs it runs at once: how finely a caller splits a replicate range."""
        ...

    def submit(self, jobs: Iterable[ReplicateJob]) -> None: ...

    def results(self) -> Iterator[ReplicateBatch]:
        """Batches of every submitted job not cancelled, as they finish (any order)."""
        ...

    def cancel(self, jobs: Iterable[ReplicateJob]) -> None: ...

    def watch(self, watcher: Watcher | None) -> None:
        """Report each replicate as it finishes where the executor can (None: stop)."""
        ...

    def close(self) -> None: ...


@dataclass
class LocalExecutor:
    """Jobs in submission order in this process, each run when the caller asks for the next
    result (so a cancelled job is never rendered)."""

    context: Any = None  # an open Vulkan context to reuse (lavapipe, or the GPU)
    device: str = "lavapipe"
    _pending: list[ReplicateJob] = field(default_factory=list)
    _watcher: Watcher | None = None

    def __post_init__(self) -> None:
        if self.context is not None:
            seed_context(self.device, self.context)

    @property
    def parallelism(self) -> int:
        return 1

    def submit(self, jobs: Iterable[ReplicateJob]) -> None:
        self._pending.extend(jobs)

    def results(self) -> Iterator[ReplicateBatch]:
        while self._pending:
            job = self._pending.pop(0)
            yield run_job(job) if self._watcher is None else self._watched(job, self._watcher)

    def _watched(self, job: ReplicateJob, watcher: Watcher) -> ReplicateBatch:
        """The job one replicate at a time, each reported: one batch, as run_job's."""
        watcher(job, 0)
        parts = []
        for k in range(job.first, job.stop):
            parts.append(run_job(replace(job, first=k, stop=k + 1)))
            watcher(job, k + 1 - job.first)
        return merge_batches(job, parts)

    def cancel(self, jobs: Iterable[ReplicateJob]) -> None:
        drop = set(jobs)
        self._pending = [j for j in self._pending if j not in drop]

    def watch(self, watcher: Watcher | None) -> None:
        self._watcher = watcher

    def close(self) -> None:
        self._pending.clear()


def merge_batches(job: ReplicateJob, parts: list[ReplicateBatch]) -> ReplicateBatch:
    """Consecutive batches of one process as the one batch of ``job``, their union."""
    return ReplicateBatch(job, [s for b in parts for s in b.seeds],
                          np.concatenate([b.images for b in parts]),
                          [t for b in parts for t in b.seconds],
                          sum_counters([b.counters for b in parts]), parts[0].provenance,
                          parts[0].worker)


def _executing(dask_worker) -> list[str]:
    """On a worker: the keys of the tasks its threads are running now (not those queued)."""
    return [str(ts.key) for ts in dask_worker.state.executing]


class DaskExecutor:
    """Jobs on a Dask distributed cluster. ``task`` is what a worker calls on a job (run_job;
    tests give a wrapper that dies or hangs once)."""

    def __init__(self, address: str | None = None, workers: int | None = None,
                 job_timeout: float | None = None, gpu_workers: int = 0,
                 task: Callable[[ReplicateJob], ReplicateBatch] = run_job) -> None:
        from distributed import Client, LocalCluster

        self.cluster = None
        if address is None:
            # One thread per worker process: a worker renders one job at a time, and lavapipe
            # or Mitsuba's LLVM backend uses the cores itself.
            self.cluster = LocalCluster(
                n_workers=workers or 1, threads_per_worker=1, processes=True,
                dashboard_address=None, resources={"GPU": 1} if gpu_workers else None,
            )
            address = self.cluster.scheduler_address
        try:
            self.client = Client(address, timeout=CONNECT_TIMEOUT)
        except (OSError, ValueError, TypeError) as exc:
            if self.cluster is not None:
                self.cluster.close()
            raise ConnectionError(f"cannot reach the Dask scheduler at {address!r}: {exc}") from exc
        self.task = task
        self.job_timeout = job_timeout
        self._futures: dict[Any, Any] = {}  # job -> future
        self._ac = None
        self._last_poll = 0.0

    @property
    def address(self) -> str:
        return self.client.scheduler.address

    @property
    def parallelism(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def _check_gpu(self) -> None:
        workers = self.client.scheduler_info()["workers"].values()
        if not any(w.get("resources", {}).get("GPU", 0) >= 1 for w in workers):
            raise JobError(f"no worker of the cluster at {self.address} advertises a GPU, which "
                           "this run's jobs need (start one with `dask worker ADDRESS "
                           "--resources GPU=1`)")

    def submit(self, jobs: Iterable[ReplicateJob]) -> None:
        from distributed import as_completed

        jobs = list(jobs)
        if any(j.needs_gpu for j in jobs):
            self._check_gpu()
        new = []
        for job in jobs:
            future = self.client.submit(
                self.task, job, key=job.key, pure=False,
                resources={"GPU": 1} if job.needs_gpu else None,
            )
            self._futures[job] = future
            new.append(future)
        if self._ac is None:
            self._ac = as_completed(new)
        else:
            self._ac.update(new)

    def results(self) -> Iterator[ReplicateBatch]:
        started: dict[str, float] = {}
        while self._ac is not None and not self._ac.is_empty():
            future = self._next(started)
            if future is None:
                continue
            if future.cancelled():
                continue
            if future.status == "error":
                exc = future.exception()
                if isinstance(exc, ProvenanceMismatchError):
                    raise ProvenanceMismatchError(str(exc))
                raise JobError(f"job {future.key} failed: {type(exc).__name__}: {exc}")
            batch: ReplicateBatch = future.result()
            self._futures.pop(batch.job, None)
            yield batch

    def _next(self, started: dict[str, float]):
        """The next finished future; meanwhile restarts workers stuck on one job too long."""
        if self.job_timeout is None:
            return next(self._ac)
        while True:
            done = self._ac.next_batch(block=False) if self._ac.has_ready() else []
            if done:
                for extra in done[1:]:  # put the others back for the following calls
                    self._ac.add(extra)
                return done[0]
            if time.monotonic() - self._last_poll >= POLL_SECONDS:
                self._restart_stuck(started)
                self._last_poll = time.monotonic()
            time.sleep(0.05)

    def _restart_stuck(self, started: dict[str, float]) -> None:
        """Timed from when a worker is first seen running the job (not queued for it), to the
        poll's resolution; a restarted worker's job goes back to the scheduler."""
        now = time.monotonic()
        stuck = []
        try:
            running = self.client.run(_executing, on_error="return")
        except OSError:
            return  # a worker going away mid-poll: the scheduler reschedules its jobs
        live = set()
        for worker, keys in running.items():
            if isinstance(keys, BaseException):
                continue
            for key in keys:
                live.add((worker, key))
                if now - started.setdefault(f"{worker} {key}", now) > self.job_timeout:
                    stuck.append(worker)
        for name in [n for n in started if tuple(n.split(" ", 1)) not in live]:
            started.pop(name)
        if stuck:
            self.client.restart_workers(sorted(set(stuck)), raise_for_error=False)

    def cancel(self, jobs: Iterable[ReplicateJob]) -> None:
        futures = [self._futures.pop(j) for j in jobs if j in self._futures]
        if futures:
            self.client.cancel(futures)

    def watch(self, watcher: Watcher | None) -> None:
        """Nothing to do: a worker cannot call back, results() reports whole jobs."""

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def make_executor(cluster: str | None = None, workers: int | None = None,
                  context: Any = None, device: str = "lavapipe",
                  job_timeout: float | None = None) -> Executor:
    """``--cluster ADDRESS`` connects, ``--workers N`` starts a local cluster (its workers
    advertise the GPU when the run is on one), neither runs here."""
    if cluster is not None or workers is not None:
        return DaskExecutor(cluster, workers, job_timeout=job_timeout,
                            gpu_workers=int(device == "gpu" and cluster is None))
    return LocalExecutor(context=context, device=device)
