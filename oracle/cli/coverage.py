"""`vpt coverage`: which renderer paths (specialization constants, material and geometry
features, lights, env transforms, path lengths) the validate corpus reaches.

Exit status: 0 every feature has a scene (or is a declared gap), 1 some feature has none.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from oracle.cli.common import write_json
from oracle.cli.output_paths import check_output_file
from oracle.verdicts.image.coverage import COVERAGE_TABLE_FEATURES, collect
from oracle.verdicts.image.validate import SCENES_DIR
from scenes.coverage import closed_form_manifests, report
from vpt_common.atomic_write import write_text_atomic

EXIT_UNCOVERED = 1


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "coverage",
        help="feature x scene table of the validate corpus; exit 1 if a feature has no scene",
        description=(
            "Detect, per scene of the validate corpus (manifests whose 'tests' name 'validate'),"
            " which features it reaches: every specialization-constant value, texture kind, "
            "wrap mode, alpha mode in camera / bounce / shadow rays, sidedness, emission, "
            "instance transforms, lights, env transforms and path lengths. Exit 0 when every "
            "feature has a scene, 1 otherwise."
        ),
    )
    p.add_argument("--json", type=Path, help="write {feature: [scenes]} and the gaps as JSON")
    p.add_argument("--markdown", type=Path, help="write the table as Markdown (docs/coverage.md)")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    for path, option in ((args.json, "--json"), (args.markdown, "--markdown")):
        if path is not None:
            check_output_file(path, option)
    facts = collect()
    scenes = [f.name for f in facts]
    # ...and the loader's conventions, reached by the closed-form scenes (not validated).
    text, rows, convention_rows, missing = report(
        facts, collect(closed_form_manifests(SCENES_DIR)), COVERAGE_TABLE_FEATURES)
    print(text, end="")
    if args.markdown is not None:
        write_text_atomic(args.markdown, text)
    if args.json is not None:
        write_json(args.json, {"scenes": scenes, "features": rows, "uncovered": missing,
                               "conventions": convention_rows,
                               "gaps": {ft.name: ft.gap for ft in COVERAGE_TABLE_FEATURES
                                        if ft.gap}})
    if missing:
        print(f"vpt coverage: {len(missing)} feature(s) without a scene: {', '.join(missing)}")
    return EXIT_UNCOVERED if missing else 0
