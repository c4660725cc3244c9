"""`vpt report`: the HTML convergence report. Runs the commands whose JSON the folder lacks
(validate, converge, calibrate, chi2, checks, stress; mutants on request) into it, then builds
the pages from those files only (oracle/report). A step is run again when its recorded
request differs.

Exit status: 0 the report was written (whatever the verdicts), 2 bad input, 3 no device.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from tqdm import tqdm

from oracle.cli import calibrate, checks, chi2, converge, mutants, stress, validate
from oracle.cli.common import check_shader_dir, write_json
from oracle.cli.output_paths import check_output_folder
from oracle.report import data as files
from oracle.verdicts.validate import SCENES_DIR, corpus
from scenes import load_scene
from scenes.errors import InputError

QUICK_SCENES = ("default", "cornell")  # `make run` and CI: two scenes at CI size
STEPS = ("validate", "converge", "calibrate", "chi2", "checks", "stress", "mutants")
# Points whose chi-square tables the index shows as heat maps (in the quick slice, too).
CHI2_SHOWN = ("diffuse,theta=30", "specular,theta=60,r=0.5", "combined,theta=60,r=0.5,m=0,orange")
STAMP = "steps.json"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "report",
        help="self-contained HTML report: verdicts, error against time, equal-time images",
        description=(
            "Write an HTML report (index.html and one page per scene, images and plots "
            "embedded, works offline) from the JSON and EXR files of vpt validate, converge, "
            "calibrate, chi2, checks, stress and mutants in the output folder; the commands "
            "whose files are "
            "missing (or were made for another request) are run first."
        ),
    )
    p.add_argument("scenes", nargs="*", type=Path,
                   help="manifests (default: --quick: default and cornell; else the validate "
                        "corpus)")
    p.add_argument("--shader-dir", type=Path, help="report on these shaders (default: built-in)")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe")
    p.add_argument("-o", "--output", type=Path, default=Path("reports/out"),
                   help="report folder (default reports/out)")
    p.add_argument("--quick", action="store_true", help="CI size for every step")
    p.add_argument("--steps", default="validate,converge,calibrate,chi2,checks,stress",
                   help="comma-separated steps to run when their files are missing "
                        f"(of {','.join(STEPS)}; default all but mutants)")
    p.add_argument("--with-mutants", action="store_true", help="also run the defect catalogue")
    p.add_argument("--fresh", action="store_true", help="run every step again")
    p.set_defaults(handler=run)


def _scene_paths(args: argparse.Namespace) -> list[Path]:
    if args.scenes:
        return list(args.scenes)
    if args.quick:
        return [SCENES_DIR / f"{name}.json" for name in QUICK_SCENES]
    return corpus()


def _commands(args: argparse.Namespace, scenes: list[Path]) -> dict[str, list[str]]:
    out = args.output
    shader = ["--shader-dir", str(args.shader_dir)] if args.shader_dir else []
    names = [str(s) for s in scenes]
    quick = ["--quick"] if args.quick else []
    calibrate = (["--pairs", "4", "--scale", "0.5", "--renderer", "vulkan"] if args.quick
                 else ["--pairs", "20"])
    samples = ["--samples", "100000"] if args.quick else []
    return {
        "validate": ["validate", *names, *shader, "--device", args.device,
                     "--json", str(out / files.VALIDATE), "--maps", str(out / files.MAPS_DIR)],
        "converge": ["converge", *names, *shader, "--device", args.device,
                     "-o", str(out / files.CONVERGE_DIR), *quick],
        # A/A needs no shader under test beyond the pass itself; one scene keeps it small.
        "calibrate": ["calibrate", names[0], *calibrate, "--json", str(out / files.CALIBRATE)],
        "chi2": ["chi2", *samples, *shader, "--json", str(out / files.CHI2),
                 "--dump-dir", str(out / files.CHI2_TABLES_DIR), "--keep-tables", *CHI2_SHOWN],
        "checks": ["checks", *shader, "--json", str(out / files.CHECKS)],
        "stress": ["stress", *quick, *shader, "--json", str(out / files.STRESS)],
        "mutants": ["mutants", "--level", "image", "--json", str(out / files.MUTANTS)],
    }


def _vpt(argv: list[str]) -> int:
    """One step, parsed as `vpt` parses it; its errors propagate to `vpt report`'s handler
    (one line, exit 2 or 3), so a failed step stops the report."""
    parser = argparse.ArgumentParser(prog="vpt")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in (validate, converge, calibrate, chi2, checks, stress, mutants):
        command.register(sub)
    args = parser.parse_args(argv)
    return int(args.handler(args) or 0)


def _output_of(step: str) -> str:
    return {"validate": files.VALIDATE, "converge": files.CONVERGE,
            "calibrate": files.CALIBRATE, "chi2": files.CHI2, "checks": files.CHECKS,
            "stress": files.STRESS, "mutants": files.MUTANTS}[step]


def _stamps(out: Path) -> dict[str, Any]:
    try:
        return json.loads((out / STAMP).read_text())
    except (OSError, ValueError):
        return {}


def run(args: argparse.Namespace) -> int:
    from oracle.report.build import build_report
    from oracle.report.provenance import collect

    steps = [s.strip() for s in args.steps.split(",") if s.strip()]
    if args.with_mutants and "mutants" not in steps:
        steps.append("mutants")
    unknown = [s for s in steps if s not in STEPS]
    if unknown:
        raise InputError(None, f"--steps: unknown step(s) {', '.join(unknown)} (of {STEPS})")
    scenes = _scene_paths(args)
    for path in scenes:
        if not path.is_file():
            raise InputError(path, "scene file not found")
        load_scene(path)  # a broken scene is exit 2 before any step runs or anything is written
    check_shader_dir(args.shader_dir)
    check_output_folder(args.output, "--output")
    args.output.mkdir(parents=True, exist_ok=True)

    commands = _commands(args, scenes)
    stamps = {} if args.fresh else _stamps(args.output)
    codes: dict[str, int] = {}
    for step in tqdm(steps, desc="vpt report", unit="step", file=sys.stderr):
        target = args.output / _output_of(step)
        if target.is_file() and stamps.get(step) == commands[step]:
            print(f"vpt report: {step}: {target} is up to date", flush=True)
            continue
        print(f"vpt report: {step}: vpt {' '.join(commands[step])}", flush=True)
        target.unlink(missing_ok=True)  # a failed step must not leave a stale file behind
        codes[step] = _vpt(commands[step])  # 1 (a failed verdict) is reported, not fatal
        stamps[step] = commands[step]
        write_json(args.output / STAMP, stamps)

    write_json(args.output / files.PROVENANCE, collect(args.device, {
        "scenes": [str(s) for s in scenes], "shader_dir": str(args.shader_dir or "built-in"),
        "quick": args.quick, "commands": {s: " ".join(commands[s]) for s in steps},
        "exit_codes": codes, "validate_master_seed": 1,
        "converge_seeds": "see converge/converge.json scenes[].settings.seeds",
    }))
    pages = build_report(args.output)
    print(f"vpt report: {len(pages)} page(s); open {pages[0].resolve()}")
    return 0
