"""`vpt levels`: the table of false-alarm levels (oracle/stats/levels.py) every verdict reads —
family, family-wise level, how it is split among the family's tests, and what the family is.

Exit status 0. ``--json`` prints the same rows as one JSON object on stdout.
"""

from __future__ import annotations

import argparse
import json

from oracle.stats.levels import LEVELS, Level

HEADER = ("family", "level", "split", "description")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "levels",
        help="the false-alarm level of every family of tests, and how each is split",
        description=(
            "Print the one table of false-alarm levels every verdict, command default and test "
            "reads (oracle/stats/levels.py): per family of tests its family-wise level, how "
            "that level is split among the family's tests (Šidák over scenes, over channels, "
            "...) and what the family is."
        ),
    )
    p.add_argument("--json", action="store_true",
                   help="print {\"levels\": [{family, alpha, split, description}, ...]}")
    p.set_defaults(handler=run)


def table(rows: list[Level]) -> str:
    """The rows as aligned text: per family a line of family, level and split, and under it the
    description (two lines, as one would not fit a terminal)."""
    cells = [HEADER, *((r.family, f"{r.alpha:g}", r.split, r.description) for r in rows)]
    fw, lw = (max(len(c[i]) for c in cells) for i in (0, 1))
    indent = " " * (fw + lw + 4)
    return "".join(f"{f:<{fw}}  {lv:<{lw}}  {split}\n{indent}{what}\n"
                   for f, lv, split, what in cells)


def run(args: argparse.Namespace) -> int:
    rows = list(LEVELS.values())
    if args.json:
        print(json.dumps({"levels": [r.to_json() for r in rows]}, indent=2, ensure_ascii=False))
    else:
        print(table(rows), end="")
    return 0
