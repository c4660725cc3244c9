"""Faults of the replicate executor on a local Dask cluster over loopback: a worker that dies
mid-job or hangs is replaced and its job rendered elsewhere, with the verdict unchanged bit for
bit; a worker built from other sources refuses its job with one line. The verdict is compared
with the one-process run of the same scene (master seed 1, tiny budget)."""

from __future__ import annotations

import numpy as np
import pytest

from oracle.executor.executors import DaskExecutor
from oracle.executor.provenance import ProvenanceMismatchError
from oracle.stats.levels import LEVELS
from oracle.verdicts.image.validate import ValidateOptions, corpus, scene_alpha, validate_scene
from tests.helpers.executor import (
    MARKER_ENV,
    die_once,
    foreign_project,
    hang_once,
    small_manifest,
)

ALPHA = scene_alpha(LEVELS["image"].alpha, len(corpus()))  # a corpus scene's share


@pytest.fixture(scope="module")
def ctx():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return small_manifest(tmp_path_factory.mktemp("scene"))


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("reference-cache")


@pytest.fixture(scope="module")
def baseline(scene, cache, ctx):
    """The one-process verdict (it also fills the reference cache, so the faults hit the
    Vulkan jobs the sequential test waits on)."""
    return validate_scene(scene, ALPHA, ValidateOptions(cache_dir=cache), ctx)


def same_verdict(a, b) -> None:
    assert a.passed == b.passed and a.failures == b.failures
    assert a.verdict.to_json() == b.verdict.to_json()
    assert a.sequential.to_json() == b.sequential.to_json()
    assert a.vulkan.seeds == b.vulkan.seeds
    assert np.array_equal(a.vulkan.images, b.vulkan.images)
    assert np.array_equal(a.mitsuba.images, b.mitsuba.images)


def test_killed_worker_job_is_retried_and_the_verdict_is_unchanged(
        scene, cache, ctx, baseline, tmp_path, monkeypatch):
    marker = tmp_path / "died"
    monkeypatch.setenv(MARKER_ENV, str(marker))
    ex = DaskExecutor(workers=2, task=die_once)
    try:
        report = validate_scene(scene, ALPHA, ValidateOptions(cache_dir=cache, executor=ex), ctx)
    finally:
        ex.close()
    assert marker.exists(), "no worker died: the fault was not injected"
    same_verdict(report, baseline)


def test_hung_worker_is_restarted_and_the_verdict_is_unchanged(
        scene, cache, ctx, baseline, tmp_path, monkeypatch):
    marker = tmp_path / "hung"
    monkeypatch.setenv(MARKER_ENV, str(marker))
    # far above a tiny job's seconds on a loaded machine, far below the hang's hour
    ex = DaskExecutor(workers=2, task=hang_once, job_timeout=20.0)
    try:
        report = validate_scene(scene, ALPHA, ValidateOptions(cache_dir=cache, executor=ex), ctx)
    finally:
        ex.close()
    assert marker.exists(), "no job hung: the fault was not injected"
    same_verdict(report, baseline)


def test_worker_of_another_build_refuses_with_one_line(scene, cache, ctx):
    ex = DaskExecutor(workers=1)
    try:
        ex.client.run(foreign_project)
        with pytest.raises(ProvenanceMismatchError) as info:
            validate_scene(scene, ALPHA, ValidateOptions(cache_dir=cache, executor=ex), ctx)
    finally:
        ex.close()
    message = str(info.value)
    assert "\n" not in message and "refuses the job" in message
    assert "0.0.0+another-build" in message and "project" in message
