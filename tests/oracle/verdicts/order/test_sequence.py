"""The fail-fast pipeline of `vpt validate --shader-dir --fail-fast`
(oracle.verdicts.order.sequence):
scenes and the battery's stopping forms merged by rate is the greedy order of the union of the
two catalogues' halves; checks that catch nothing are left to the full battery."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from oracle.verdicts.order.scene_order import greedy_order
from oracle.verdicts.order.sequence import pipeline


def _toy(seed: int) -> tuple[dict[str, set[str]], dict[str, set[str]], dict[str, float]]:
    rng = np.random.default_rng(seed)
    image = [f"i{k}" for k in range(12)]
    shader = [f"s{k}" for k in range(9)]
    scenes = {f"scene{k}": {d for d in image if rng.random() < 0.3} for k in range(5)}
    checks = {f"check{k}": {d for d in shader if rng.random() < 0.3} for k in range(5)}
    seconds = {n: float(rng.uniform(0.1, 10.0)) for n in itertools.chain(scenes, checks)}
    return scenes, checks, seconds


def test_merging_by_rate_is_the_greedy_order_of_the_union():
    for seed in range(20):
        scenes, checks, seconds = _toy(seed)
        scene_rows = greedy_order(scenes, {s: seconds[s] for s in scenes})
        check_rows = greedy_order(checks, {c: seconds[c] for c in checks}, item="check")
        union = greedy_order({**scenes, **checks}, seconds)
        steps = pipeline([Path(f"{s}.json") for s in scenes], list(checks), scene_rows,
                         check_rows)
        # the union's greedy order, checks that caught nothing (not in the pipeline) left out
        expected = [r["scene"] for r in union if r["scene"] in scenes or r["new_defects"]]
        assert [s.name for s in steps] == expected, seed


def test_checks_not_chosen_or_catching_nothing_are_not_steps():
    scene_rows = [{"scene": "a", "defects_per_second": 2.0, "new_defects": ["x"]}]
    check_rows = [{"check": "c1", "defects_per_second": 3.0, "new_defects": ["y"]},
                  {"check": "c2", "defects_per_second": 1.0, "new_defects": ["z"]},
                  {"check": "c3", "defects_per_second": 0.0, "new_defects": []}]
    steps = pipeline([Path("b.json"), Path("a.json")], ["c1", "c3"], scene_rows, check_rows)
    assert [(s.kind, s.name) for s in steps] == [("check", "c1"), ("scene", "a"),
                                                 ("scene", "b")]
