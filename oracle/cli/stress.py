"""`vpt stress`: the stiff-and-extreme battery. Each case is a small procedural scene at
an extreme (roughness 0 and 1, grazing angles, normal maps at scale 100, degenerate triangles,
10^6 dynamic range, 1e-4 to 1e5 scales, 10^5 frames, seeds near 2^32, 0 to 64 bounces, the
roulette's clamps, a tiny firefly clamp), judged by agreement with Mitsuba (the `vpt validate`
statistics), a closed form, or a Vulkan-only A/B test, with the shader's NaN / Inf / negative
sample counts. docs/stress.md has the table.

Exit status: 0 every case passed (expected failures detected), 1 a case failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from tqdm import tqdm

from oracle.cli.common import (
    add_executor_options,
    check_executor_options,
    check_shader_dir,
    open_executor,
    require,
    write_json,
)
from oracle.cli.limits import check_finite
from oracle.cli.output_paths import check_output_file, check_output_folder
from oracle.stats.levels import LEVELS
from oracle.verdicts.stress.battery import (
    CaseOutcome,
    per_test_alpha,
    provenance,
    run_case,
)
from oracle.verdicts.stress.cases import CASES
from scenes.errors import InputError

EXIT_FAILED = 1


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("stress", help="the stiff-and-extreme battery: extremes judged against "
                                      "Mitsuba, closed forms and Vulkan-only A/B tests",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, help="write one object per case, levels and provenance")
    p.add_argument("-o", "--out", type=Path, metavar="DIR",
                   help="work folder for the cases' scenes (default: a temporary folder)")
    p.add_argument("--only", nargs="+", metavar="NAME", help="these cases only")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    p.add_argument("--quick", action="store_true",
                   help="the representative part CI runs (the pytest marker 'stress')")
    p.add_argument("--alpha", type=float, default=LEVELS["stress"].alpha,
                   help="family-wise level over the run's tests (default "
                        f"{LEVELS['stress'].alpha}; `vpt levels` lists every family's)")
    p.add_argument("--shader-dir", type=Path, help="stress these shaders (default: built-in)")
    add_executor_options(p)
    p.set_defaults(handler=run)


def _select(args: argparse.Namespace) -> list:
    names = {c.name for c in CASES}
    unknown = sorted(set(args.only or ()) - names)
    if unknown:
        raise InputError(None, f"--only: no stress case named {', '.join(unknown)} "
                               "(see vpt stress --list)")
    chosen = [c for c in CASES if (not args.only or c.name in args.only)
              and (not args.quick or c.quick)]
    return chosen


def _row(o: CaseOutcome) -> str:
    status = "PASS" if o.passed else "FAIL"
    if o.expected_failure:
        status += " (expected failure detected)" if o.detected else " (NOT detected)"
    p = f"{o.p_value:9.3g}" if o.p_value is not None else "        -"
    mdb = f"{100 * o.mdb:6.2f} %" if o.mdb is not None else "      -"
    return (f"{o.name:30s} {o.group:12s} p {p}  mdb {mdb}  NaN/Inf/neg "
            f"{o.nan}/{o.inf}/{o.negative}  {o.seconds:6.1f} s  {status}\n    {o.note}"
            + "".join(f"\n    ! {f}" for f in o.failures if not o.expected_failure))


def run(args: argparse.Namespace) -> int:
    check_finite("--alpha", args.alpha, 1e-12, 0.5)
    if args.json is not None:
        check_output_file(args.json, "--json")
    if args.out is not None:
        check_output_folder(args.out, "--out")
    check_shader_dir(args.shader_dir)
    check_executor_options(args)
    cases = _select(args)
    if args.list:
        for c in cases:
            print(f"{c.name:30s} {c.group:12s} {'+'.join(c.judged_by):18s} "
                  f"{'quick ' if c.quick else '      '}{c.stresses}")
        return 0
    require("mitsuba", "vpt stress")
    from vulkan_pt.renderer import open_context

    alpha = per_test_alpha(args.alpha, cases)
    print(f"vpt stress: {len(cases)} case(s), battery level {args.alpha:g} (Šidák: "
          f"{alpha:.3g} per test)", flush=True)
    context = open_context("lavapipe")
    executor = open_executor(args, context)
    start = time.perf_counter()
    outcomes: list[CaseOutcome] = []
    with tempfile.TemporaryDirectory() as tmp:
        work = args.out if args.out is not None else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        for case in tqdm(cases, unit="case", file=sys.stderr, leave=False):
            o = run_case(case, work, alpha, context, shader_dir=args.shader_dir,
                         executor=executor,
                         progress=lambda m: tqdm.write(f"  {m}", file=sys.stderr))
            outcomes.append(o)
            tqdm.write(_row(o))
    seconds = time.perf_counter() - start
    failed = [o for o in outcomes if not o.passed]
    print(f"{len(outcomes) - len(failed)} of {len(outcomes)} case(s) passed in {seconds:.0f} s"
          + (f"; failed: {', '.join(o.name for o in failed)}" if failed else ""))
    if args.json is not None:
        write_json(args.json, {
            "description": "vpt stress: the stiff-and-extreme battery (docs/stress.md). One "
                           "object per case: judged_by (agreement = vpt validate against "
                           "Mitsuba, energy = a closed form, vulkan_only = an A/B or "
                           "deterministic check), passed, expected_failure (a power "
                           "demonstration: passes when detected), nan/inf/negative sample "
                           "counts from the shader, energy {measured, expected, tolerance, "
                           "se, bound}, p_value, mdb (smallest detectable relative bias), "
                           "note.",
            "battery_alpha": args.alpha, "test_alpha": alpha, "tests": sum(c.tests() for c in
                                                                            cases),
            "quick": bool(args.quick), "only": args.only, "battery_cases": len(CASES),
            "seconds": seconds, "passed": not failed,
            "shader_dir": str(args.shader_dir) if args.shader_dir else "built-in",
            "provenance": {**provenance(), "command": "vpt " + " ".join(sys.argv[1:])},
            "cases": [o.to_json() for o in outcomes],
        })
    return EXIT_FAILED if failed else 0
