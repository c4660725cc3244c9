"""`vpt report`: the HTML convergence report. Runs the commands whose JSON the folder lacks
(validate, converge, calibrate, chi2, checks, stress; mutants on request) into it, then builds
the pages from those files only (oracle/report). A step is run again when its recorded
request differs.

Exit status: 0 the report was written (whatever the verdicts), 2 bad input, 3 no device.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path
from typing import Any

from tqdm import tqdm

from oracle.cli import calibrate, checks, chi2, converge, mutants, stress, validate
from oracle.cli.common import (
    add_executor_options,
    check_shader_dir,
    close_executors,
    executor_args,
    executors_opened,
    open_executor,
    write_json,
)
from oracle.cli.output_paths import check_output_folder
from oracle.cli.report_steps import CHI2_SHOWN, STEPS, size
from oracle.report import data as files
from oracle.verdicts.image.validate import SCENES_DIR, corpus
from scenes import load_scene
from scenes.errors import InputError

EXECUTOR_STEPS = ("validate", "calibrate", "stress", "mutants")  # take --cluster
STAMP = "steps.json"
TIMINGS = "seconds"  # steps.json's entry for each step's wall and CPU seconds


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
                   help="manifests (default: --quick: the quick scene, env_rough; else the "
                        "validate corpus)")
    p.add_argument("--shader-dir", type=Path, help="report on these shaders (default: built-in)")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe")
    p.add_argument("-o", "--output", type=Path, default=Path("reports/out"),
                   help="report folder (default reports/out)")
    p.add_argument("--quick", action="store_true",
                   help="the quick subset of every step (oracle/cli/report_steps.py): minutes "
                        "on 2 cores, every section still there")
    p.add_argument("--steps", default="validate,converge,calibrate,chi2,checks,stress",
                   help="comma-separated steps to run when their files are missing "
                        f"(of {','.join(STEPS)}; default all but mutants)")
    p.add_argument("--with-mutants", action="store_true", help="also run the defect catalogue")
    p.add_argument("--fresh", action="store_true", help="run every step again")
    add_executor_options(p)
    p.set_defaults(handler=run)


def _scene_paths(args: argparse.Namespace) -> list[Path]:
    if args.scenes:
        return list(args.scenes)
    scenes = size(args.quick).scenes
    return [SCENES_DIR / f"{name}.json" for name in scenes] if scenes else corpus()


def _commands(args: argparse.Namespace, scenes: list[Path]) -> dict[str, list[str]]:
    out = args.output
    shader = ["--shader-dir", str(args.shader_dir)] if args.shader_dir else []
    names = [str(s) for s in scenes]
    own = {step: list(s.args) for step, s in size(args.quick).steps.items()}
    return {
        # the stress cases run in their own step (the stress table), not twice
        "validate": ["validate", *names, *own["validate"], *shader,
                     *(["--no-stress-cases"] if shader else []), "--device", args.device,
                     "--json", str(out / files.VALIDATE), "--maps", str(out / files.MAPS_DIR)],
        "converge": ["converge", *names, *own["converge"], *shader, "--device", args.device,
                     "-o", str(out / files.CONVERGE_DIR)],
        # A/A needs no shader under test beyond the pass itself; one scene keeps it small.
        "calibrate": ["calibrate", names[0], *own["calibrate"],
                      "--json", str(out / files.CALIBRATE)],
        "chi2": ["chi2", *own["chi2"], *shader, "--json", str(out / files.CHI2),
                 "--dump-dir", str(out / files.CHI2_TABLES_DIR), "--keep-tables", *CHI2_SHOWN],
        "checks": ["checks", *own["checks"], *shader, "--json", str(out / files.CHECKS)],
        "stress": ["stress", *own["stress"], *shader, "--json", str(out / files.STRESS)],
        "mutants": ["mutants", "--level", "image", *own["mutants"],
                    "--json", str(out / files.MUTANTS)],
    }


def _vpt(argv: list[str]) -> int:
    """One step, parsed as `vpt` parses it; its errors propagate to `vpt report`'s handler
    (one line, exit 2 or 3), so a failed step stops the report. The executors it opens are
    closed when it ends."""
    parser = argparse.ArgumentParser(prog="vpt")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in (validate, converge, calibrate, chi2, checks, stress, mutants):
        command.register(sub)
    args = parser.parse_args(argv)
    before = executors_opened()
    try:
        return int(args.handler(args) or 0)
    finally:
        close_executors(keep=before)


def _output_of(step: str) -> str:
    return {"validate": files.VALIDATE, "converge": files.CONVERGE,
            "calibrate": files.CALIBRATE, "chi2": files.CHI2, "checks": files.CHECKS,
            "stress": files.STRESS, "mutants": files.MUTANTS}[step]


def _stamps(out: Path) -> dict[str, Any]:
    try:
        return json.loads((out / STAMP).read_text())
    except (OSError, ValueError):
        return {}


def _cpu_seconds() -> float:
    """User + system time of this process (every thread: lavapipe's, Dr.Jit's) and its
    children so far."""
    return sum(r.ru_utime + r.ru_stime for r in (resource.getrusage(resource.RUSAGE_SELF),
                                                  resource.getrusage(resource.RUSAGE_CHILDREN)))


def _timed(argv: list[str]) -> tuple[int, dict[str, float]]:
    wall, cpu = time.perf_counter(), _cpu_seconds()
    code = _vpt(argv)
    return code, {"wall_s": round(time.perf_counter() - wall, 2),
                  "cpu_s": round(_cpu_seconds() - cpu, 2)}


def run(args: argparse.Namespace) -> int:
    from oracle.executor.provenance import record, vulkan_device
    from oracle.report.build import build_report
    from vulkan_pt.renderer import open_context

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
    # one executor for every step that renders replicates (not part of a step's stamp: where the
    # replicates ran does not change its output)
    executor_opts = executor_args(args, open_executor(args))
    stamps = {} if args.fresh else _stamps(args.output)
    timings = {} if args.fresh else stamps.pop(TIMINGS, {})
    codes: dict[str, int] = {}
    for step in tqdm(steps, desc="vpt report", unit="step", file=sys.stderr):
        target = args.output / _output_of(step)
        if target.is_file() and stamps.get(step) == commands[step]:
            print(f"vpt report: {step}: {target} is up to date", flush=True)
            continue
        print(f"vpt report: {step}: vpt {' '.join(commands[step])}", flush=True)
        target.unlink(missing_ok=True)  # a failed step must not leave a stale file behind
        # 1 (a failed verdict) is reported, not fatal
        codes[step], timings[step] = _timed(commands[step]
                                            + (executor_opts if step in EXECUTOR_STEPS else []))
        print(f"vpt report: {step}: {timings[step]['wall_s']:.1f} s wall, "
              f"{timings[step]['cpu_s']:.1f} s CPU", flush=True)
        stamps[step] = commands[step]
        write_json(args.output / STAMP, {**stamps, TIMINGS: timings})

    # The seconds of the steps this run made, and of earlier runs for the files it kept.
    settings = {
        "scenes": [str(s) for s in scenes], "shader_dir": str(args.shader_dir or "built-in"),
        "quick": args.quick, "size": size(args.quick).to_json(),
        "commands": {s: " ".join(commands[s]) for s in steps},
        "exit_codes": codes, "step_seconds": {s: timings[s] for s in steps if s in timings},
        "validate_master_seed": 1,
        "converge_seeds": "see converge/converge.json scenes[].settings.seeds",
    }
    write_json(args.output / files.PROVENANCE,
               record(vulkan=vulkan_device(open_context(args.device)), settings=settings))
    pages = build_report(args.output)
    print(f"vpt report: {len(pages)} page(s); open {pages[0].resolve()}")
    return 0
