"""Two writers of one reference-cache entry at once (two workers, or two runs sharing a cache,
finishing the same request): the entry stays whole, and a reader polling meanwhile sees either
no entry yet or a whole one, never a torn file. The writers run in separate processes, as
workers do; their results are the same request's (bit-identical images), as the cache key
promises. The companion races two writers that write in place and shows the reader catches
them."""

from __future__ import annotations

import json
import multiprocessing as mp
import time
from pathlib import Path

import numpy as np

from engines.replicates import ReplicateResult
from reference.ground_truth import _load_cached, store_reference

SHAPE = (96, 128, 3)  # a write of ~2 MB takes long enough for the reader to land inside it
KEY = "0" * 64
ROUNDS = 15


def _result(writer: int) -> ReplicateResult:
    images = np.random.default_rng(7).random((8, *SHAPE))
    return ReplicateResult.from_images(
        "mitsuba", list(images), list(range(8)), 16, [float(writer)] * 8,
        info={"cache_key": KEY, "variant": "test", "settings": {}})


def _write(cache: str, writer: int, start, in_place: bool) -> None:
    result = _result(writer)
    start.wait()
    for _ in range(ROUNDS):
        if not in_place:
            store_reference(result, Path(cache))
            continue
        # what a cache without write-then-rename would do
        with open(Path(cache) / f"{KEY}.npz", "wb") as f:
            np.savez_compressed(f, mean=result.mean, variance_of_mean=result.variance_of_mean,
                                images=result.images)
        info = result.summary()
        (Path(cache) / f"{KEY}.json").write_text(json.dumps(info))


def _race(cache: Path, in_place: bool) -> tuple[int, int]:
    """(reads, torn reads): torn is an entry whose json is there but that does not load whole,
    or one that vanished after it had been whole."""
    ctx = mp.get_context("spawn")
    start = ctx.Barrier(3)
    writers = [ctx.Process(target=_write, args=(str(cache), w, start, in_place)) for w in (1, 2)]
    for p in writers:
        p.start()
    start.wait()
    expected = _result(1)
    reads = torn = 0
    seen_whole = False
    while any(p.is_alive() for p in writers):
        present = (cache / f"{KEY}.json").exists()
        got = _load_cached(cache, KEY, SHAPE)
        reads += 1
        if got is None:
            torn += present or seen_whole
        else:
            seen_whole = True
            assert np.array_equal(got.images, expected.images)
        time.sleep(0.001)
    for p in writers:
        p.join(timeout=60)
        assert p.exitcode == 0
    return reads, torn


def test_two_concurrent_writers_leave_a_whole_entry_and_readers_never_see_a_torn_one(tmp_path):
    reads, torn = _race(tmp_path, in_place=False)
    print(f"{reads} reads while two processes wrote the entry {ROUNDS} times each; {torn} torn")
    assert reads > 10 and torn == 0
    final = _load_cached(tmp_path, KEY, SHAPE)
    assert final is not None and np.array_equal(final.images, _result(1).images)
    assert final.seconds in ([1.0] * 8, [2.0] * 8)  # one writer's, whole
    assert not list(tmp_path.glob(".*.tmp")), "a writer left its temporary file behind"


def test_writers_in_place_are_caught_tearing_the_entry(tmp_path):
    reads, torn = _race(tmp_path, in_place=True)
    print(f"{reads} reads while two processes wrote in place; {torn} torn")
    assert torn > 0
