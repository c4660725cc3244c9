"""`vpt validate`: is the Vulkan pass unbiased? Vulkan replicates against Mitsuba replicates on
each scene, one verdict per scene at the suite's Šidák share, one exit code for all.

Exit status: 0 every scene passed, 1 a bias (or a NaN / Inf sample) was found, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

from oracle.cli.common import require, write_json
from oracle.cli.output_paths import check_output_file, check_output_folder
from oracle.verdicts.shader_battery import run_battery
from oracle.verdicts.validate import (
    SUITE_ALPHA,
    SceneReport,
    ValidateOptions,
    corpus,
    scene_alpha,
    validate_scene,
    write_maps,
)
from scenes import load_scene
from scenes.errors import InputError

EXIT_BIAS = 1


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
    p.add_argument("--shader-dir", type=Path, help="validate these shaders (default: built-in)")
    p.add_argument("--budget", type=float, metavar="SECONDS",
                   help="Vulkan sampling seconds per scene (default: the manifests' budgets)")
    p.add_argument("--alpha", type=float, default=SUITE_ALPHA,
                   help=f"family-wise false-alarm level over all scenes (default {SUITE_ALPHA})")
    p.add_argument("--seed", type=int, default=1, help="master seed (fixed; never re-pick it)")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe")
    p.add_argument("--json", type=Path, help="write every scene's verdict and figures")
    p.add_argument("--junit", type=Path, help="write a JUnit XML report (one case per scene)")
    p.add_argument("--maps", type=Path, metavar="DIR",
                   help="write per-pixel z and q maps and both means as EXR")
    p.add_argument("--no-cache", action="store_true", help="render Mitsuba again")
    p.add_argument("--technique", choices=("mis", "nee", "bsdf"), default="mis",
                   help="how the Vulkan pass reaches the environment: light and BRDF sampling "
                        "with MIS (default), light sampling alone, BRDF sampling alone; each "
                        "must agree with Mitsuba")
    p.add_argument("--max-bounces", type=int,
                   help="override the scenes' path length on both sides (Mitsuba max_depth "
                        "= B + 1)")
    p.add_argument("--no-shader-checks", action="store_true",
                   help="with --shader-dir: skip the shader-level battery (chi-square grid, "
                        "pointwise, normalisation, albedo vs the Mitsuba plugin, MIS, alias, "
                        "sampler), which otherwise runs on the directory too")
    p.set_defaults(handler=run)


def _check(args: argparse.Namespace) -> None:
    if not 0.0 < args.alpha < 0.5:
        raise InputError(None, f"--alpha {args.alpha}: must be in (0, 0.5)")
    if args.budget is not None and not 0.1 <= args.budget <= 36000:
        raise InputError(None, f"--budget {args.budget}: must be in [0.1, 36000] seconds")
    if args.max_bounces is not None and not 0 <= args.max_bounces <= 64:
        raise InputError(None, f"--max-bounces {args.max_bounces}: must be in [0, 64]")
    if not 0 <= args.seed < 2**32:
        raise InputError(None, f"--seed {args.seed}: must be in [0, 2^32)")
    for path in args.scenes:
        if not path.is_file():
            raise InputError(path, "scene file not found")
    if args.shader_dir is not None and not (args.shader_dir / "include").is_dir():
        raise InputError(args.shader_dir, "--shader-dir is not a shader directory (no include/)")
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
            f"{r.seconds['vulkan'] + r.seconds['mitsuba']:.1f} s"
            + "".join(f"\n     {f}" for f in r.failures))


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


def run(args: argparse.Namespace) -> int:
    _check(args)
    require("mitsuba", "vpt validate")
    from vulkan_pt.renderer import open_context

    paths = list(args.scenes) or corpus()
    alpha = scene_alpha(args.alpha, len(paths))
    opts = ValidateOptions(alpha=args.alpha, master_seed=args.seed, shader_dir=args.shader_dir,
                           device=args.device, budget_seconds=args.budget,
                           use_cache=not args.no_cache, technique=args.technique,
                           max_bounces=args.max_bounces)
    context = open_context(args.device)
    start = time.perf_counter()
    reports = []
    print(f"vpt validate: {len(paths)} scene(s), suite level {args.alpha:g} "
          f"(Šidák: {alpha:.3g} per scene)", flush=True)
    for path in paths:
        report = validate_scene(path, alpha, opts, context,
                                progress=lambda m: print(f"  {m}", file=sys.stderr, flush=True))
        reports.append(report)
        print(_line(report), flush=True)
        if args.maps is not None:
            write_maps(report, args.maps)
    shader = []
    if args.shader_dir is not None and not args.no_shader_checks:
        print("shader-level battery on", args.shader_dir, flush=True)
        with tempfile.TemporaryDirectory() as tmp:
            shader = run_battery(args.shader_dir, "not rejects", Path(tmp) / "battery.xml")
        for t in shader:
            if not t.passed:
                print(f"FAIL shader check {t.module}::{t.name}: {t.message}", flush=True)
    seconds = time.perf_counter() - start
    failed = [r for r in reports if not r.passed]
    shader_failed = [t for t in shader if not t.passed]
    print(f"{len(reports) - len(failed)} of {len(reports)} scene(s) passed"
          + (f", {len(shader) - len(shader_failed)} of {len(shader)} shader checks passed"
             if shader else "") + f" in {seconds:.1f} s")
    if args.json is not None:
        write_json(args.json, {"alpha": args.alpha, "scene_alpha": alpha, "seed": args.seed,
                               "seconds": seconds, "passed": not failed and not shader_failed,
                               "scenes": [r.to_json() for r in reports],
                               "shader_checks": [t.__dict__ for t in shader]})
    if args.junit is not None:
        write_junit(args.junit, reports, seconds)
    return EXIT_BIAS if failed or shader_failed else 0
