"""The verdict's renders as executor jobs: one scene's looks of the engine under test and its
Mitsuba reference submitted at once, judged as their batches stream back, and cancelled when the
scene has decided; several scenes in flight on an executor that runs jobs side by side.

A scene's Vulkan replicates are split at the sequential test's look boundaries (and each look's
batch into ``parallelism`` jobs), so the replicates a decision saw are exactly the batches below
its last look, whatever else had finished. Replicate k's image depends on (scene, settings, master
seed, k) only (oracle.executor.jobs), so where a job ran never changes a verdict.

Progress (Bars): one bar per request rendering, on stderr, replicate by replicate in this
process and job by job from a cluster; off by itself where stderr is not a terminal.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from engines.contract import EngineConfig
from engines.replicates import ReplicateResult
from oracle.executor.assemble import assemble, ordered, split
from oracle.executor.executors import Executor
from oracle.executor.jobs import ReplicateBatch, ReplicateJob
from oracle.executor.provenance import Provenance
from oracle.stats.sequential import LookResult, SequentialTest, SequentialVerdict
from scenes.model import Scene
from scenes.settings import RenderSettings

BAR_FORMAT = "{desc}: replicate {n_fmt}/{total_fmt} |{bar}| {elapsed} elapsed, {remaining} left"


@dataclass
class Bars:
    """Progress bars on stderr, one per request rendering ("[3/19] cornell mitsuba reference:
    replicate 3/16 ... 05:02 left"), each gone when its request is done (the verdict's line
    follows). ``disable`` is tqdm's: None (the default) turns them off where stderr is not a
    terminal, so logs and tests stay clean; True is --no-progress."""

    disable: bool | None = None
    scenes: int = 0  # the run's scene count, for each bar's "[i/N]" (0: no index)
    _bars: dict[str, Any] = field(default_factory=dict)  # name -> tqdm
    _jobs: dict[ReplicateJob, list] = field(default_factory=dict)  # job -> [bar, counted]
    _index: dict[str, int] = field(default_factory=dict)  # scene -> its place in the run

    @property
    def active(self) -> bool:
        return not self.disable if self.disable is not None else sys.stderr.isatty()

    def label(self, scene: str) -> str:
        """The scene as its bars name it: "[i/N] name", i in the order scenes are first seen."""
        i = self._index.setdefault(scene, len(self._index) + 1)
        return f"[{i}/{max(self.scenes, i)}] {scene}" if self.scenes else scene

    def open(self, name: str, total: int, jobs: Iterable[ReplicateJob] = ()) -> None:
        """A bar of ``total`` replicates, fed by these jobs' progress (job())."""
        self.close(name)
        self._bars[name] = tqdm(total=total, desc=name, bar_format=BAR_FORMAT, leave=False,
                                file=sys.stderr, dynamic_ncols=True, disable=not self.active)
        for job in jobs:
            self._jobs[job] = [name, 0]

    def job(self, job: ReplicateJob, done: int) -> None:
        """``done`` of the job's replicates have finished (an executor's Watcher)."""
        entry = self._jobs.get(job)
        if entry is None or entry[0] not in self._bars:
            return
        bar = self._bars[entry[0]]
        if done == 0 and bar.n == 0:  # rendering starts here: time the bar from now, not
            bar.reset(bar.total)      # from when its jobs were queued behind others
        if done > entry[1]:
            bar.update(done - entry[1])
            entry[1] = done

    @contextmanager
    def counting(self, name: str, total: int) -> Iterator[Callable[[int], None] | None]:
        """A progress callback for one range rendered here (told the replicates done so far,
        0 first), its bar closed after: the bar opens at the first call, so a cache hit, which
        never calls, shows none. None when the bars are off, so the caller renders as it would
        without them."""
        if not self.active:
            yield None
            return

        def tell(done: int) -> None:
            if name not in self._bars:
                self.open(name, total)
            bar = self._bars[name]
            bar.update(done - bar.n)

        try:
            yield tell
        finally:
            self.close(name)

    def close(self, name: str) -> None:
        bar = self._bars.pop(name, None)
        if bar is not None:
            bar.close()

    def release(self, jobs: Iterable[ReplicateJob]) -> None:
        """Close the bars these jobs feed: their request is done (or cancelled)."""
        for job in jobs:
            entry = self._jobs.pop(job, None)
            if entry is not None:
                self.close(entry[0])


def write_above_bars(message: str, file: Any = None) -> None:
    """A line (on stderr by default) above whatever bars are showing: a print would tear them.
    Flushed, so a log that is a pipe gets each line as it happens."""
    out = file if file is not None else sys.stderr
    tqdm.write(message, file=out)
    out.flush()


def chunk(replicates: int, parallelism: int) -> int:
    """Jobs per range: one per worker, so a range finishes in one round."""
    return max(1, math.ceil(replicates / max(1, parallelism)))


@dataclass
class Reference:
    """One Mitsuba request (scene, settings, K): the cache entry when there is one, else jobs
    whose batches become the same result render_reference would return, stored in the cache."""

    path: Path
    scene: Scene
    settings: RenderSettings
    replicates: int
    provenance: Provenance
    cache_dir: Path | None = None
    use_cache: bool = True
    label: str = ""
    result: ReplicateResult | None = None
    jobs: list[ReplicateJob] = field(default_factory=list)
    seconds: float = 0.0
    batches: list[ReplicateBatch] = field(default_factory=list)
    bars: Bars | None = None  # a bar for the replicates it renders (none on a cache hit)
    bar: str = ""  # its name
    _key: str = ""

    def prepare(self, parallelism: int) -> None:
        from reference.ground_truth import reference_cache_lookup

        start = time.perf_counter()
        self._key, self.result = reference_cache_lookup(
            self.scene, self.settings, self.replicates, self.cache_dir, self.use_cache)
        self.seconds = time.perf_counter() - start
        if self.result is None:
            self.jobs = split(self.path, "mitsuba", self.settings, 0, self.replicates,
                              chunk(self.replicates, parallelism), self.provenance,
                              label=self.label)
            if self.bars is not None:
                self.bars.open(self.bar or self.label, self.replicates, self.jobs)

    def feed(self, batch: ReplicateBatch) -> None:
        from reference.ground_truth import reference_result, store_reference

        self.batches.append(batch)
        self.seconds += batch.counters.get("job_seconds", 0.0)
        if sum(len(b.seeds) for b in self.batches) < self.replicates:
            return
        batches = ordered(self.batches)
        self.result = reference_result([i for b in batches for i in b.images],
                                       [s for b in batches for s in b.seeds],
                                       [t for b in batches for t in b.seconds],
                                       self.settings, self._key)
        self.result.info["workers"] = sorted({b.worker for b in batches})
        if self.use_cache:
            store_reference(self.result, self.cache_dir)


@dataclass
class PassReference:
    """The Vulkan pass as the reference side (the cross-device check's device B): all K
    replicates as jobs, assembled as the one-process loop would."""

    path: Path
    settings: RenderSettings
    replicates: int
    config: EngineConfig
    provenance: Provenance
    label: str = ""
    result: ReplicateResult | None = None
    jobs: list[ReplicateJob] = field(default_factory=list)
    seconds: float = 0.0
    batches: list[ReplicateBatch] = field(default_factory=list)

    def prepare(self, parallelism: int) -> None:
        self.jobs = split(self.path, "vulkan", self.settings, 0, self.replicates,
                          chunk(self.replicates, parallelism), self.provenance, self.config,
                          self.label)

    def feed(self, batch: ReplicateBatch) -> None:
        self.batches.append(batch)
        self.seconds += batch.counters.get("job_seconds", 0.0)
        if sum(len(b.seeds) for b in self.batches) == self.replicates:
            self.result = assemble(self.batches)


@dataclass
class SceneJobs:
    """One scene's sequential verdict over jobs: the test side's replicates judged look by look
    against the reference side's (Mitsuba, or the pass on another device). ``plan`` is the
    caller's, carried along."""

    name: str
    path: Path
    settings: RenderSettings  # the test side's
    test: SequentialTest
    reference: Reference | PassReference
    config: EngineConfig
    provenance: Provenance  # the Vulkan jobs'
    plan: Any = None
    say: Callable[[str], None] = lambda _m: None
    engine: str = ""  # the engine under test's spec; "" is the built-in pass
    bars: Bars | None = None  # a bar for the test side's replicates
    bar: str = ""  # its name
    vulkan_jobs: list[ReplicateJob] = field(default_factory=list)
    statistics_seconds: float = 0.0
    _vulkan: dict[int, ReplicateBatch] = field(default_factory=dict)  # by first replicate
    _reference_jobs: set[ReplicateJob] = field(default_factory=set)

    def jobs(self, parallelism: int) -> list[ReplicateJob]:
        """The reference's jobs first (every look needs it whole), then each look's."""
        self.reference.prepare(parallelism)
        self._reference_jobs = set(self.reference.jobs)
        self.vulkan_jobs = []
        have = 0
        for look in self.test.planned:
            k_a = look.replicates[0]
            self.vulkan_jobs += split(self.path, "vulkan", self.settings, have, k_a,
                                      chunk(k_a - have, parallelism), self.provenance,
                                      self.config, f"{self.name} look", self.engine)
            have = k_a
        if self.bars is not None:
            self.bars.open(self.bar or self.name, self.test.planned[-1].replicates[0],
                           self.vulkan_jobs)
        return self.reference.jobs + self.vulkan_jobs

    @property
    def done(self) -> bool:
        return self.test.done

    def outstanding(self) -> list[ReplicateJob]:
        got = {b.job for b in self._vulkan.values()} | {b.job for b in self.reference.batches}
        return [j for j in self.reference.jobs + self.vulkan_jobs if j not in got]

    def feed(self, batch: ReplicateBatch) -> list[LookResult]:
        """Take the batch; then every look its replicates complete (none once decided)."""
        if batch.job in self._reference_jobs:
            self.reference.feed(batch)
            if self.bars is not None and self.reference.result is not None:
                self.bars.release(self.reference.jobs)
        else:
            self._vulkan[batch.job.first] = batch
        taken = []
        while not self.test.done and self.reference.result is not None:
            k_a = self.test.next_replicates[0]
            have = [b for b in self._prefix() if b.job.stop <= k_a]
            if not have or have[-1].job.stop < k_a:
                break
            start = time.perf_counter()
            look = self.test.look(np.concatenate([b.images for b in have]).astype(np.float32),
                                  self.reference.result.images)
            self.statistics_seconds += time.perf_counter() - start
            taken.append(look)
            self.say(f"{self.name}: look {len(self.test.looks)} of {len(self.test.planned)}: "
                     f"p = {look.p_value:.3g} (level {look.look.level:.3g})"
                     f"{' - rejected' if look.rejected else ''}")
        return taken

    def _prefix(self) -> list[ReplicateBatch]:
        """The batches that tile replicates [0, n) for the largest n received."""
        out, k = [], 0
        while k in self._vulkan:
            out.append(self._vulkan[k])
            k = self._vulkan[k].job.stop
        return out

    def vulkan(self) -> ReplicateResult:
        """The replicates the decision saw (those of later looks that arrived are left out)."""
        used = self.test.looks[-1].look.replicates[0]
        return assemble([b for b in self._prefix() if b.job.stop <= used])

    def vulkan_seconds(self) -> float:
        used = self.test.looks[-1].look.replicates[0]
        return sum(b.counters.get("job_seconds", 0.0) for b in self._prefix()
                   if b.job.stop <= used)

    def result(self) -> tuple[ReplicateResult, ReplicateResult, SequentialVerdict]:
        assert self.reference.result is not None
        return self.vulkan(), self.reference.result, self.test.result()


def stream(starts: Iterator[Callable[[], SceneJobs]], executor: Executor,
           ahead: int = 1, bars: Bars | None = None) -> Iterator[SceneJobs]:
    """Decided scenes, in the order of ``starts``. At most ``ahead`` scenes have jobs in flight
    (a start plans its scene in this process while the executor renders the others'); a decided
    scene's outstanding jobs are cancelled, and so is everything when the caller stops early.
    ``bars`` follow each batch (and, where the executor reports them, each replicate); a
    decided scene's bars close before it is yielded."""
    flight: list[SceneJobs] = []
    owner: dict[ReplicateJob, SceneJobs] = {}
    starts = iter(starts)
    exhausted = False

    def fill() -> None:
        nonlocal exhausted
        while not exhausted and sum(not s.done for s in flight) < ahead:
            start = next(starts, None)
            if start is None:
                exhausted = True
                return
            run = start()
            jobs = run.jobs(executor.parallelism)
            flight.append(run)
            owner.update(dict.fromkeys(jobs, run))
            executor.submit(jobs)

    def decided() -> Iterator[SceneJobs]:
        while flight and flight[0].done:
            yield flight.pop(0)

    watching = bars is not None and bars.active
    if watching:
        executor.watch(bars.job)
    try:
        fill()
        while flight:
            for batch in executor.results():
                run = owner.pop(batch.job, None)
                if run is None or run.done:
                    continue  # a cancelled job that had already finished
                if bars is not None:
                    bars.job(batch.job, len(batch.seeds))
                run.feed(batch)
                if run.done:
                    executor.cancel(run.outstanding())
                    for job in run.outstanding():
                        owner.pop(job, None)
                    if bars is not None:
                        bars.release(run.reference.jobs + run.vulkan_jobs)
                    yield from decided()
                    fill()
                if not flight:
                    break
            else:
                if flight and not flight[0].done:  # nothing left to wait for: a bug, not a hang
                    raise RuntimeError(f"{flight[0].name}: the executor returned every job but "
                                       "the sequential test has not decided")
            yield from decided()
    finally:
        left = [job for job in owner]
        if left:
            executor.cancel(left)
        if watching:
            executor.watch(None)
        if bars is not None:
            bars.release(left)


def gather(executor: Executor, jobs: list[ReplicateJob]) -> list[ReplicateBatch]:
    """Run ``jobs`` to the end (nothing else is in flight): their batches, in job order."""
    executor.submit(jobs)
    want = set(jobs)
    got: dict[ReplicateJob, ReplicateBatch] = {}
    for batch in executor.results():
        if batch.job in want:
            got[batch.job] = batch
        if len(got) == len(want):
            break
    return [got[j] for j in jobs]
