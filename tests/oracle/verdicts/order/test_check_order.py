"""The battery's fail-fast order (oracle.verdicts.order.check_order): every catalogue-named check is
in it with the defects that name it, and the table in the tree is exactly what the generator
writes from the costs file it names (generated, not kept by hand: a hand edit is told apart)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from oracle.catalogues.vpt_shaders import MUTATIONS
from oracle.shader_checks.registry import COMPANION_IDS
from oracle.verdicts.order.check_order import ORDER_FILE, build, catches, load_rows, main

ROOT = Path(__file__).resolve().parents[4]


def test_catches_are_the_catalogues_caught_by():
    caught = catches()
    assert set(caught) <= COMPANION_IDS
    assert set().union(*caught.values()) == {m.name for m in MUTATIONS}
    assert caught["sampler_range"] == {"unit_float_rounds_to_one"}


def test_the_table_in_the_tree_is_the_generated_one(tmp_path):
    table = json.loads(ORDER_FILE.read_text())
    costs = ROOT / table["sources"]["costs"]
    regenerated = build(costs)
    assert regenerated["order"] == table["order"] == load_rows()
    covered = set().union(*(set(r["new_defects"]) for r in table["order"]))
    assert covered == {m.name for m in MUTATIONS}  # every shader-level entry has a check
    edited = dict(table, order=table["order"][::-1])  # companion: a hand reorder differs
    assert regenerated["order"] != edited["order"]
    out = tmp_path / "order.json"
    assert main(["build", str(costs), "-o", str(out)]) == 0
    assert json.loads(out.read_text())["order"] == table["order"]


def test_unmeasured_checks_come_last_and_unknown_ones_are_refused(tmp_path):
    costs = tmp_path / "costs.json"
    costs.write_text(json.dumps({"seconds": {"sampler_range": 0.1}}))
    table = build(costs)
    assert table["order"][0]["check"] == "sampler_range"
    assert all(r["seconds_to_pass"] is None for r in table["order"][1:])
    assert "sampler_range" not in table["not_measured"] and "chi2_diffuse" in table["not_measured"]
    costs.write_text(json.dumps({"seconds": {"mis_strict": 0.1}}))  # no entry names it
    with pytest.raises(ValueError, match="catch no catalogue entry"):
        build(costs)
