"""`vpt levels` prints the table of oracle/stats/levels.py as it is: one row per family with its
level, split and description, the same rows as JSON with --json, and a --help."""

from __future__ import annotations

import json

import pytest

from oracle.cli.levels import table
from oracle.cli.main import main
from oracle.stats.levels import LEVELS, Level


def test_the_text_table_shows_every_family(capsys):
    assert main(["levels"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["family", "level", "split"] and lines[1].strip() == "description"
    rows = lines[2:]
    assert len(rows) == 2 * len(LEVELS)
    for (head, what), row in zip(zip(rows[::2], rows[1::2], strict=True), LEVELS.values(),
                                 strict=True):
        family, level, split = head.split(maxsplit=2)
        assert (family, float(level), split) == (row.family, row.alpha, row.split)
        assert what.strip() == row.description


def test_json_is_the_table(capsys):
    assert main(["levels", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["levels"]
    assert rows == [{"family": r.family, "alpha": r.alpha, "split": r.split,
                     "description": r.description} for r in LEVELS.values()]


def test_the_text_follows_the_rows_it_is_given():
    """The companion: another level in a row shows in the text (the output is not fixed)."""
    rows = [Level("image", 2e-3, "s", "d")]
    assert table(rows).splitlines()[2].split() == ["image", "0.002", "s"]
    assert table(rows) != table(list(LEVELS.values())[:1])


def test_help_names_the_options(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["levels", "--help"])
    out = capsys.readouterr().out
    assert exit_.value.code == 0 and "--json" in out and "false-alarm" in out
