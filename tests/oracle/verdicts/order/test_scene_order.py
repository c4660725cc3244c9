"""The fail-fast order (oracle.verdicts.order.scene_order): greedy defects per second on a toy
catalogue, scenes the table does not name last, and the table in the tree is exactly what the
generator writes from the figures it names (it is generated, not kept by hand — the companion
sees a hand edit fail that check)."""

from __future__ import annotations

import json
from pathlib import Path

from oracle.verdicts.order.scene_order import (
    ORDER_FILE,
    build,
    fail_fast_order,
    greedy_order,
    load_order,
    main,
)

ROOT = Path(__file__).resolve().parents[4]


def test_greedy_takes_most_defects_per_second_first():
    caught = {"slow": {"a", "b", "c", "d"}, "fast": {"a", "b"}, "other": {"c"}}
    seconds = {"slow": 10.0, "fast": 1.0, "other": 2.0, "none": 0.5}
    rows = greedy_order(caught, seconds)
    assert [r["scene"] for r in rows] == ["fast", "other", "slow", "none"]
    assert rows[2]["new_defects"] == ["d"]  # what the earlier scenes caught is not counted again


def test_unnamed_scenes_keep_their_order_after_the_table():
    paths = [Path(f"{n}.json") for n in ("x", "b", "y", "a")]
    assert [p.stem for p in fail_fast_order(paths, ["a", "b"])] == ["a", "b", "x", "y"]


def test_the_table_in_the_tree_is_the_generated_one(tmp_path):
    table = json.loads(ORDER_FILE.read_text())
    src = table["sources"]
    regenerated = build(ROOT / src["catalogue"], ROOT / src["validate"])
    assert regenerated["order"] == table["order"]
    assert load_order()[:1] == [table["order"][0]["scene"]]
    # companion: a hand-reordered table is told apart
    edited = dict(table, order=table["order"][::-1])
    assert regenerated["order"] != edited["order"]
    out = tmp_path / "order.json"
    assert main([str(ROOT / src["catalogue"]), str(ROOT / src["validate"]), "-o", str(out)]) == 0
    assert json.loads(out.read_text())["order"] == table["order"]
