"""A scene that rejects at an early look stops there on any executor: the same looks and verdict
in this process and on a two-worker local cluster, its later looks' jobs cancelled (in this
process never rendered). The scene is made biased on purpose: the firefly clamp far below its
radiance. Master seed 1, tiny budget."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest

from oracle.executor.executors import DaskExecutor, LocalExecutor
from oracle.executor.jobs import run_job
from oracle.stats.levels import LEVELS
from oracle.verdicts.image.validate import ValidateOptions, corpus, scene_alpha, validate_scenes
from tests.helpers.executor import small_manifest

ALPHA = scene_alpha(LEVELS["image"].alpha, len(corpus()))  # a corpus scene's share


@pytest.fixture(scope="module")
def ctx():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


class CountingExecutor(LocalExecutor):
    """This process's executor, counting the jobs it rendered."""

    rendered: int = 0

    def results(self):
        while self._pending:
            self.rendered += 1
            yield run_job(self._pending.pop(0))


def _pending_after_cancel(client, wait_s: float = 10.0) -> int:
    """Futures of the client still scheduled or running once the cancellations have reached
    the scheduler (a cancel is a message: the futures' states change a moment later)."""
    deadline = time.monotonic() + wait_s
    while True:
        pending = [f for f in list(client.futures.values()) if f.status == "pending"]
        if not pending or time.monotonic() > deadline:
            return len(pending)
        time.sleep(0.1)


def test_a_rejecting_scene_stops_early_on_every_executor(ctx, tmp_path):
    scenes = [small_manifest(tmp_path, name) for name in ("two_suns", "far_shadow")]
    opts = ValidateOptions(max_clamp=0.05, cache_dir=tmp_path / "cache")
    here = CountingExecutor(context=ctx)
    local = list(validate_scenes(scenes, ALPHA, replace(opts, executor=here), ctx))
    cluster = DaskExecutor(workers=2)
    try:
        remote = list(validate_scenes(scenes, ALPHA, replace(opts, executor=cluster), ctx))
        left = _pending_after_cancel(cluster.client)
    finally:
        cluster.close()
    stopped = [r for r in local if r.sequential.stopped_early]
    assert stopped, "the clamped scenes did not stop early: the test shows nothing"
    for a, b in zip(local, remote, strict=True):
        assert not a.passed and not b.passed
        assert a.sequential.to_json() == b.sequential.to_json()
        assert np.array_equal(a.vulkan.images, b.vulkan.images)
    # the jobs of the looks not taken never rendered here: reference + the looks taken
    used = sum(len(r.sequential.looks) for r in local)
    assert here.rendered == used + 2  # and one reference job per scene (parallelism 1)
    assert left == 0, "jobs of a decided scene were left on the cluster"
