"""Progress bars change nothing but the terminal: a watched executor in this process renders a job
one replicate at a time and gives the same batch (the pass's bit for bit; Mitsuba's to float32
rounding, as any two renders of one replicate are), so does a pilot rendered one replicate at a
time, and a verdict with bars on is the verdict without them, every bar having seen each
replicate it stood for. Off the terminal the bars are off by themselves."""

from __future__ import annotations

import io
import sys
from dataclasses import replace

import numpy as np
import pytest

from oracle.executor.assemble import split
from oracle.executor.executors import LocalExecutor
from oracle.stats.levels import LEVELS
from oracle.verdicts.image.jobs import Bars
from oracle.verdicts.image.validate import (
    ValidateOptions,
    budget_sides,
    corpus,
    engine_replicates,
    init_reference,
    provenance,
    scene_alpha,
    scene_budget,
    validate_scenes,
)
from tests.helpers.executor import small_manifest

ALPHA = scene_alpha(LEVELS["image"].alpha, len(corpus()))


@pytest.fixture(scope="module")
def ctx():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


def _batches(executor: LocalExecutor, jobs) -> list:
    executor.submit(jobs)
    return list(executor.results())


def test_a_watched_executor_renders_the_same_batches(ctx, tmp_path):
    path = small_manifest(tmp_path, "two_suns")
    opts = ValidateOptions()
    _, _, budget, settings = scene_budget(path, opts)
    vk, mi = budget_sides(budget, settings, opts)
    init_reference(opts.device)
    jobs = (split(path, "vulkan", vk, 0, 5, 5, provenance("vulkan", opts), opts.engine_config())
            + split(path, "mitsuba", mi, 1, 4, 3, provenance("mitsuba")))
    plain = _batches(LocalExecutor(context=ctx), jobs)
    told: list[tuple[str, int]] = []
    watched = LocalExecutor(context=ctx)
    watched.watch(lambda job, done: told.append((job.side, done)))
    seen = _batches(watched, jobs)
    assert told == [("vulkan", d) for d in range(6)] + [("mitsuba", d) for d in range(4)]
    for a, b in zip(plain, seen, strict=True):
        assert a.job == b.job and a.seeds == b.seeds and a.images.dtype == b.images.dtype
        if a.job.side == "vulkan":
            assert np.array_equal(a.images, b.images)
        else:  # Mitsuba's LLVM threads add a pixel's samples in no fixed order
            np.testing.assert_allclose(a.images, b.images, rtol=1e-5, atol=1e-7)
        timing = {"seconds", "job_seconds"}
        assert ({k: v for k, v in a.counters.items() if k not in timing}
                == {k: v for k, v in b.counters.items() if k not in timing})
    watched.watch(None)
    told.clear()
    _batches(watched, jobs[:1])
    assert told == []  # unwatched again: whole jobs, as before


def test_a_pilot_rendered_replicate_by_replicate_is_the_same(ctx, tmp_path):
    path = small_manifest(tmp_path, "far_shadow")
    opts = ValidateOptions()
    _, _, _, settings = scene_budget(path, opts)
    told: list[int] = []
    whole = engine_replicates(path, settings, 3, opts, ctx, first=2)
    one_by_one = engine_replicates(path, settings, 3, opts, ctx, first=2, progress=told.append)
    assert told == [0, 1, 2, 3]
    assert whole.seeds == one_by_one.seeds and np.array_equal(whole.images, one_by_one.images)


def test_render_reference_reports_each_replicate_and_nothing_on_a_hit(tmp_path):
    from reference.ground_truth import render_reference
    from scenes import load_scene

    path = small_manifest(tmp_path, "two_suns")
    scene, _ = load_scene(path)
    _, _, _, settings = scene_budget(path, ValidateOptions())
    told: list[int] = []
    first = render_reference(scene, settings, 3, cache_dir=tmp_path / "c", progress=told.append)
    assert told == [0, 1, 2, 3] and not first.info["cache_hit"]
    told.clear()
    again = render_reference(scene, settings, 3, cache_dir=tmp_path / "c", progress=told.append)
    assert told == [] and again.info["cache_hit"]


def test_a_verdict_with_bars_is_the_verdict_without(ctx, tmp_path, monkeypatch):
    """The run with bars renders the references; the run without reads them from the cache (a
    second Mitsuba render would differ in float32 rounding), so the verdicts match exactly."""
    scenes = [small_manifest(tmp_path, name) for name in ("two_suns", "far_shadow")]
    opts = ValidateOptions(cache_dir=tmp_path / "cache")
    closed: list[tuple[str, int, int]] = []
    close = Bars.close

    def record(self: Bars, name: str) -> None:
        if name in self._bars:
            closed.append((name, self._bars[name].n, self._bars[name].total))
        close(self, name)

    monkeypatch.setattr(Bars, "close", record)
    bars = Bars(disable=False, scenes=2)  # on, though stderr is pytest's capture
    shown = list(validate_scenes(scenes, ALPHA, replace(opts, bars=bars), ctx))
    monkeypatch.undo()
    plain = list(validate_scenes(scenes, ALPHA, opts, ctx))
    assert all(r.mitsuba.info["cache_hit"] for r in plain)
    assert not any(r.mitsuba.info["cache_hit"] for r in shown)
    for a, b in zip(plain, shown, strict=True):
        assert a.sequential.to_json() == b.sequential.to_json()
        assert np.array_equal(a.vulkan.images, b.vulkan.images)
        assert np.array_equal(a.mitsuba.images, b.mitsuba.images)
    names = [n for n, _, _ in closed]
    for i, r in enumerate(shown, 1):
        label = f"[{i}/2] {r.name}"
        assert {f"{label} pilot vpt", f"{label} pilot mitsuba", f"{label} mitsuba reference",
                f"{label} vpt"} <= set(names)
        done = {n: (k, total) for n, k, total in closed}
        assert done[f"{label} mitsuba reference"] == (8, 8)  # the tiny budget's K
        assert done[f"{label} vpt"][0] == r.vulkan.replicates  # what the decision saw
        assert done[f"{label} pilot mitsuba"] == (4, 4)
    assert bars._bars == {} and bars._jobs == {}  # every bar closed, nothing left to feed


def test_the_bars_are_off_where_stderr_is_no_terminal(monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # a log file, a pipe: no terminal
    assert not Bars().active and not Bars(disable=True).active and Bars(disable=False).active
    with Bars().counting("x", 3) as tell:
        assert tell is None  # the caller renders as it would without bars
