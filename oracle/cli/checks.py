"""`vpt checks`: the MIS and environment-sampling checks of the GLSL (the same functions, maps
and levels as the shader battery, oracle/shader_checks/registry.py), as one JSON file for the
report.

Exit status 1 if any check fails.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from oracle.cli.common import check_shader_dir, write_json
from oracle.cli.limits import MAX_CHI2_SAMPLES, MIN_CHI2_SAMPLES, check_int
from oracle.cli.output_paths import check_output_file
from oracle.shader_checks.records import ENV_SAMPLES


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "checks",
        help="MIS-weight and environment-sampling (alias table, pdf) checks of the GLSL",
        description="Run the MIS checks (power heuristic, NEE pdfs, weights summing to one, "
        "the continuation's pdf) and the environment-sampling checks (the alias table's "
        "implied pmf, texel and direction chi-square, pdf integral, pointwise pdf) on "
        "lavapipe compute kernels over the stages' own include functions.",
    )
    p.add_argument("--shader-dir", type=Path, help="shader directory (default: the built-in)")
    p.add_argument("--env-samples", type=int, default=ENV_SAMPLES,
                   help=f"samples per environment map (default {ENV_SAMPLES}, as CI)")
    p.add_argument("--json", type=Path, help="write the records here")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from oracle.shader_checks.records import all_records
    from vulkan_pt.renderer import open_context

    check_int("--env-samples", args.env_samples, MIN_CHI2_SAMPLES, MAX_CHI2_SAMPLES)
    check_shader_dir(args.shader_dir)
    if args.json is not None:
        check_output_file(args.json, "--json")
    ctx = open_context("lavapipe")
    result = all_records(ctx, args.shader_dir, args.env_samples,
                         progress=lambda line: print(line, flush=True))
    for c in result["checks"]:
        print(f"{'ok  ' if c['passed'] else 'FAIL'} {c['group']:3s} {c['case']:22s} "
              f"{c['name']:22s} {c['summary']}")
    failed = sum(not c["passed"] for c in result["checks"])
    print(f"{len(result['checks']) - failed} of {len(result['checks'])} checks passed")
    if args.json is not None:
        write_json(args.json, result)
    return 1 if failed else 0
