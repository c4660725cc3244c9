"""`vpt validate`: is the engine under test unbiased? Its replicates (the built-in Vulkan pass by
default; `--engine NAME[:ARG]` names another, docs/engines.md) against Mitsuba replicates on each
scene, one verdict per scene at the suite's Šidák share, one exit code for all. A scene the
engine cannot render is skipped with its reason, never judged.

With --shader-dir the directory is also judged by the shader-level battery and by the stress
cases only a shader change can break; with --fail-fast all of it stops at the first failure.

Exit status: 0 every scene passed, 1 a bias (or a NaN / Inf sample) was found, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from contextlib import closing
from pathlib import Path

from engines.contract import EngineConfig
from engines.registry import DEFAULT_ENGINE, make_engine
from oracle.cli import compare_devices
from oracle.cli.common import (
    add_executor_options,
    check_executor_options,
    open_executor,
    require,
    write_json,
)
from oracle.cli.output_paths import check_output_file, check_output_folder
from oracle.executor.provenance import record
from oracle.shader_checks.registry import CHECKS, GROUPS, select
from oracle.verdicts.image.jobs import Bars, write_above_bars
from oracle.verdicts.image.validate import (
    SCENE_CAP_SECONDS,
    SUITE_ALPHA,
    SceneReport,
    ValidateOptions,
    corpus,
    scene_alpha,
    unsupported,
    validate_scenes,
    write_maps,
)
from oracle.verdicts.order.check_order import load_rows as load_check_rows
from oracle.verdicts.order.scene_order import ORDER_FILE
from oracle.verdicts.order.scene_order import load_rows as load_scene_rows
from oracle.verdicts.order.sequence import Step, pipeline
from oracle.verdicts.shader_battery import BatteryRun, ShaderCheckResult
from oracle.verdicts.stress.battery import BATTERY_ALPHA as STRESS_ALPHA
from oracle.verdicts.stress.battery import CaseOutcome
from oracle.verdicts.stress.shader_cases import run_shader_cases
from scenes import load_scene
from scenes.errors import InputError
from scenes.settings import MAX_BOUNCES, MAX_SEED

EXIT_BIAS = 1


def _fraction(text: str) -> float:
    """'0.5%' -> 0.005; a bare number is a fraction ('0.005')."""
    try:
        return float(text[:-1]) / 100.0 if text.endswith("%") else float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number or a percentage") from None


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "validate",
        help="Vulkan pass vs Mitsuba: a calibrated unbiasedness verdict per scene",
        description=(
            "Render K independent Vulkan replicates and K Mitsuba replicates (cached) of each "
            "scene and test, per channel, that their expectations agree: image means, 16x16 "
            "tile means and pixels, each a Welch test over replicates (docs/validation.md). "
            "Prints each scene's p-value, estimated relative bias with its interval and the "
            "smallest bias the run could have detected. Exit 0 pass, 1 bias found, 2 bad input."
        ),
    )
    p.add_argument("scenes", nargs="*", type=Path,
                   help="manifests or glTF files (default: the CI corpus, every manifest whose "
                        "'tests' names 'validate')")
    p.add_argument("--engine", default=DEFAULT_ENGINE, metavar="NAME[:ARG]",
                   help="the engine under test (default: vpt, the built-in pass; files:DIR: "
                        "replicates another renderer wrote into DIR, laid out as docs/engines.md "
                        "says and `vpt export-corpus` lists; any engine installed under the "
                        "entry-point group vpt.engines)")
    p.add_argument("--shader-dir", type=Path,
                   help="validate these shaders (default: built-in; only for an engine with "
                        "shader-level hooks, the built-in pass)")
    p.add_argument("--budget", type=float, metavar="SECONDS",
                   help="nominal Vulkan sampling seconds per scene (samples x pixels x "
                        "a fixed cost per sample, never a timing: the same spp on a busy "
                        "machine; default: the manifests' budgets); with --target-mdb, the cap "
                        "on each scene's nominal seconds")
    p.add_argument("--target-mdb", type=_fraction, metavar="BIAS",
                   help="size both sides' spp per scene from the pilot for this detectable "
                        "relative bias of the image level, e.g. 0.5%% (Neyman allocation with "
                        "nominal costs, capped at --budget or "
                        f"{SCENE_CAP_SECONDS:g} nominal seconds per scene)")
    p.add_argument("--fail-fast", action="store_true",
                   help="stop at the first failure, trying first what catches most catalogue "
                        f"defects per second ({ORDER_FILE.name}; with --shader-dir the "
                        "battery's stopping forms interleaved by check_order.json, then the "
                        "full battery, then the stress cases); without it everything is judged")
    p.add_argument("--alpha", type=float, default=SUITE_ALPHA,
                   help=f"family-wise false-alarm level over all scenes (default {SUITE_ALPHA}; "
                        "`vpt levels` lists every family's level and split)")
    p.add_argument("--seed", type=int, default=1,
                   help="master seed of every scene's replicates (default 1, CI's; never re-pick "
                        "it): replicate k renders with seed SEED * 7919 + k (the engine under "
                        "test) or SEED * 1000003 + k (Mitsuba), mod 2^32; the pilots with "
                        "SEED + 2^31")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe")
    p.add_argument("--json", type=Path, help="write every scene's verdict and figures")
    p.add_argument("--junit", type=Path, help="write a JUnit XML report (one case per scene)")
    p.add_argument("--maps", type=Path, metavar="DIR",
                   help="write per-pixel z and q maps and both means as EXR")
    p.add_argument("--no-cache", action="store_true", help="render Mitsuba again")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bars on stderr (they show only on a terminal anyway: "
                        "which scene, which side, replicate i of K, time left)")
    p.add_argument("--technique", choices=("mis", "nee", "bsdf"), default="mis",
                   help="how the Vulkan pass reaches the environment: light and BRDF sampling "
                        "with MIS (default), light sampling alone, BRDF sampling alone; each "
                        "must agree with Mitsuba")
    p.add_argument("--sampler", choices=("sobol", "pcg"), default="sobol",
                   help="the Vulkan side's sample generator (default: Sobol; pcg: USE_PCG=1)")
    p.add_argument("--max-bounces", type=int,
                   help="override the scenes' path length on both sides (Mitsuba max_depth "
                        "= B + 1)")
    p.add_argument("--no-shader-checks", action="store_true",
                   help="with --shader-dir: skip the shader-level battery (chi-square grid, "
                        "pointwise, normalisation, albedo vs the Mitsuba plugin, MIS, alias, "
                        "sampler), which otherwise runs on the directory too")
    p.add_argument("--shader-checks", nargs="+", metavar="NAME",
                   help="with --shader-dir: these checks or groups of the battery only (default "
                        f"all; groups: {', '.join(GROUPS)}; checks: {', '.join(CHECKS)})")
    p.add_argument("--no-stress-cases", action="store_true",
                   help="with --shader-dir: skip the stress cases a shader change can break "
                        "(scales 1e-4 to 1e5, 10^4 frames, seeds near 2^32, 64 bounces, 10^6 "
                        f"dynamic range; family level {STRESS_ALPHA:g}), which otherwise run "
                        "on the directory after the scenes and the battery")
    add_executor_options(p)
    compare_devices.add_option(p)
    p.set_defaults(handler=run)


def _check(args: argparse.Namespace) -> None:
    if not 0.0 < args.alpha < 0.5:
        raise InputError(None, f"--alpha {args.alpha}: must be in (0, 0.5)")
    if args.budget is not None and not 0.1 <= args.budget <= 36000:
        raise InputError(None, f"--budget {args.budget}: must be in [0.1, 36000] seconds")
    if args.target_mdb is not None and not 1e-5 <= args.target_mdb <= 0.5:
        raise InputError(None, f"--target-mdb {args.target_mdb:g}: must be in [0.001 %, 50 %]")
    if args.max_bounces is not None and not 0 <= args.max_bounces <= MAX_BOUNCES:
        raise InputError(None, f"--max-bounces {args.max_bounces}: must be in [0, {MAX_BOUNCES}]")
    if not 0 <= args.seed <= MAX_SEED:
        raise InputError(None, f"--seed {args.seed}: must be in [0, 2^{MAX_SEED.bit_length()})")
    for path in args.scenes:
        if not path.is_file():
            raise InputError(path, "scene file not found")
    engine = make_engine(args.engine, EngineConfig(device=args.device))
    if args.shader_dir is not None:
        hooks = engine.shader_hooks()
        if hooks is None:
            raise InputError(args.shader_dir, f"--shader-dir: engine {args.engine!r} offers no "
                                              "shader-level hooks")
        hooks.check_dir(args.shader_dir)
    check_executor_options(args)
    try:
        select(args.shader_checks)
    except ValueError as e:
        raise InputError(None, f"--shader-checks: {e}") from None
    for option, path in (("--json", args.json), ("--junit", args.junit)):
        if path is not None:
            check_output_file(path, option)
    if args.maps is not None:
        check_output_folder(args.maps, "--maps")
    for path in args.scenes:  # every scene loads before anything runs or prints
        load_scene(path)


def _line(r: SceneReport) -> str:
    v = r.verdict
    head = f"{'PASS' if r.passed else 'FAIL'} {r.name:20s}"
    return (f"{head} p = {v.p_value:9.3g} (alpha {r.alpha:.2g})  bias {100 * v.rel_bias:+7.3f} % "
            f"[{100 * v.rel_bias_ci[0]:+.3f}, {100 * v.rel_bias_ci[1]:+.3f}]  detectable "
            f"{100 * v.rel_mdb_image:.2f} % image, {100 * v.rel_mdb_tile_median:.1f} % tile "
            f"(se {100 * v.rel_se['a']:.2f} / {100 * v.rel_se['b']:.2f} %)  "
            f"NaN/Inf {r.shader_invalid['nan']}/{r.shader_invalid['inf']}  "
            f"{r.seconds['vulkan'] + r.seconds['mitsuba']:.1f} s{_looks(r)}"
            + "".join(f"\n     {f}" for f in r.failures))


def _looks(r: SceneReport) -> str:
    seq, sizing = r.sequential, r.settings.get("sizing")
    out = (f"  look {len(seq.looks)}/{len(seq.planned)} ({r.vulkan.replicates} of "
           f"{r.settings['replicates']} replicates)") if seq else ""
    if sizing:
        out += (f"  sized {sizing['spp'][0]} / {sizing['spp'][1]} spp: detectable "
                f"{100 * sizing['predicted_rel_mdb']:.2f} % predicted"
                + (" (capped)" if sizing["capped"] else ""))
    return out


def write_junit(path: Path, reports: list[SceneReport], seconds: float) -> None:
    suite = ET.Element("testsuite", name="vpt validate", tests=str(len(reports)),
                       failures=str(sum(not r.passed for r in reports)), time=f"{seconds:.2f}")
    for r in reports:
        case = ET.SubElement(suite, "testcase", classname="validate", name=r.name,
                             time=f"{r.seconds['vulkan'] + r.seconds['mitsuba']:.2f}")
        ET.SubElement(case, "system-out").text = r.verdict.summary()
        if not r.passed:
            ET.SubElement(case, "failure", message="; ".join(r.failures)).text = _line(r)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def _stop(step: Step, left: list[Step]) -> None:
    print(f"--fail-fast: stopped at {step.name}; {len(left)} step(s) not run", flush=True)


def _run_steps(steps: list[Step], args: argparse.Namespace, alpha: float, opts: ValidateOptions,
               context: object, battery: BatteryRun | None
               ) -> tuple[list[SceneReport], list[ShaderCheckResult], list[Step]]:
    """Scenes (and, with --fail-fast, the battery's stopping forms) in order; with --fail-fast
    it returns at the first failure with the steps not run. Consecutive scenes stream through
    validate_scenes, so on a cluster the next scene renders while this one decides."""
    reports: list[SceneReport] = []
    decisive: list[ShaderCheckResult] = []
    i = 0
    while i < len(steps):
        if steps[i].kind == "scene":
            j = i
            while j < len(steps) and steps[j].kind == "scene":
                j += 1
            with closing(validate_scenes([s.path for s in steps[i:j]], alpha, opts, context,
                                         progress=lambda m: write_above_bars(f"  {m}"))
                         ) as scenes:
                for k, report in enumerate(scenes):
                    reports.append(report)
                    write_above_bars(_line(report), sys.stdout)
                    if args.maps is not None:
                        write_maps(report, args.maps)
                    if args.fail_fast and not report.passed:
                        _stop(steps[i + k], steps[i + k + 1:])
                        return reports, decisive, steps[i + k + 1:]
            i = j
            continue
        t = battery.decisive(steps[i].name)
        decisive.append(t)
        print(f"{'FAIL' if not t.passed else 'pass'} shader check {t.module}::{t.name} "
              f"(stopping form, {t.seconds:.1f} s){': ' + t.message if not t.passed else ''}",
              flush=True)
        if args.fail_fast and not t.passed:
            _stop(steps[i], steps[i + 1:])
            return reports, decisive, steps[i + 1:]
        i += 1
    return reports, decisive, []


def run(args: argparse.Namespace) -> int:
    _check(args)
    from vulkan_pt.renderer import open_context

    paths = list(args.scenes) or corpus()
    alpha = scene_alpha(args.alpha, len(paths))  # fail-fast skips scenes, never re-splits
    opts = ValidateOptions(alpha=args.alpha, master_seed=args.seed, shader_dir=args.shader_dir,
                           device=args.device, budget_seconds=args.budget,
                           use_cache=not args.no_cache, technique=args.technique,
                           max_bounces=args.max_bounces, sampler=args.sampler,
                           target_mdb=args.target_mdb, engine=args.engine,
                           bars=Bars(disable=True if args.no_progress else None))
    if args.compare_devices:  # the pass against itself: no Mitsuba needed
        if args.engine != DEFAULT_ENGINE:
            raise InputError(None, "--compare-devices compares the built-in pass on two "
                                   "devices; it takes no --engine")
        return compare_devices.run(args, paths, alpha, opts)
    require("mitsuba", "vpt validate")
    skipped = unsupported(paths, opts)
    for path, reason in skipped.items():
        print(f"SKIP {path.stem:20s} {reason}", flush=True)
    paths = [p for p in paths if p not in skipped]
    opts.bars.scenes = len(paths)  # the bars' "[i/N]"
    # The built-in pass opens its device when it first renders; the shader battery needs it here.
    context = open_context(args.device) if args.shader_dir is not None else None
    battery = (BatteryRun(args.shader_dir, context)
               if args.shader_dir is not None and not args.no_shader_checks else None)
    checks = [c.name for c in select(args.shader_checks)] if battery else []
    if args.fail_fast:
        steps = pipeline(paths, checks, load_scene_rows(), load_check_rows())
    else:
        steps = [Step("scene", p.stem, p, 0.0) for p in paths]
    opts.executor = open_executor(args, context, args.device)
    start = time.perf_counter()
    on = "" if args.engine == DEFAULT_ENGINE else f" of engine {args.engine}"
    print(f"vpt validate: {len(paths)} scene(s){on}, suite level {args.alpha:g} "
          f"(Šidák: {alpha:.3g} per scene)", flush=True)
    reports, decisive, left = _run_steps(steps, args, alpha, opts, context, battery)
    # --fail-fast: nothing more once anything failed (possibly the last step, nothing left)
    stopped = args.fail_fast and any(not x.passed for x in [*reports, *decisive])
    shader: list[ShaderCheckResult] = []
    if battery is not None and not stopped:
        print("shader-level battery on", args.shader_dir, flush=True)
        for t in battery.full(checks):
            shader.append(t)
            if not t.passed:
                print(f"FAIL shader check {t.module}::{t.name}: {t.message}", flush=True)
                if args.fail_fast:
                    stopped = True
                    break
    stress: list[CaseOutcome] = []
    if args.shader_dir is not None and not args.no_stress_cases and not stopped:
        print(f"stress cases a shader change can break, on {args.shader_dir} (family level "
              f"{STRESS_ALPHA:g})", flush=True)
        with tempfile.TemporaryDirectory(prefix="vpt-validate-stress-") as work:
            stress = run_shader_cases(args.shader_dir, context, Path(work),
                                      fail_fast=args.fail_fast, executor=opts.executor,
                                      progress=lambda m: print(f"  {m}", file=sys.stderr,
                                                               flush=True))
        for o in stress:
            if not o.passed:
                print(f"FAIL stress case {o.name}: {'; '.join(o.failures)}", flush=True)
    seconds = time.perf_counter() - start
    failed = [r for r in reports if not r.passed]
    shader_failed = [t for t in shader + decisive if not t.passed]
    stress_failed = [o for o in stress if not o.passed]
    print(f"{len(reports) - len(failed)} of {len(reports)} scene(s) passed"
          + (f", {len(shader) - len(shader_failed)} of {len(shader)} shader checks passed"
             if shader else "")
          + (f", {len(stress) - len(stress_failed)} of {len(stress)} stress cases passed"
             if stress else "") + f" in {seconds:.1f} s")
    any_failed = bool(failed or shader_failed or stress_failed)
    if args.json is not None:
        write_json(args.json, {"alpha": args.alpha, "scene_alpha": alpha, "seed": args.seed,
                               "seconds": seconds, "passed": not any_failed,
                               "fail_fast": args.fail_fast,
                               "not_run": [s.name for s in left if s.kind == "scene"],
                               "shader_checks_not_run": [s.name for s in left
                                                         if s.kind == "check"],
                               "target_mdb": args.target_mdb, "engine": args.engine,
                               "skipped": [{"scene": str(p), "name": p.stem, "reason": r}
                                           for p, r in skipped.items()],
                               "scenes": [r.to_json() for r in reports],
                               "shader_checks": [t.to_json() for t in shader],
                               "shader_checks_decisive": [t.to_json() for t in decisive],
                               "stress_alpha": STRESS_ALPHA if stress else None,
                               "stress_cases": [o.to_json() for o in stress],
                               "provenance": record(
                                   command="vpt " + " ".join(sys.argv[1:]))})
    if args.junit is not None:
        write_junit(args.junit, reports, seconds)
    return EXIT_BIAS if any_failed else 0
