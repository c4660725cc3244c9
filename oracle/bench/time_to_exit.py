"""Seconds from `vpt validate --shader-dir DIR --fail-fast` to exit 1, per defect of the
catalogue (image-level entries, oracle/catalogues/vpt_images.py, and shader-level ones,
oracle/catalogues/vpt_shaders.py): each entry applied to a copy of the shaders and the command
run as a user runs it, in a process of its own (imports, device, shader compilation and
pipeline creation included), with the Mitsuba references of the default cache (warm it with one
`vpt validate` first). By default every run starts as a user's new shader directory does: no
compiled SPIR-V, pipeline or kernel of an earlier run (a cache folder of its own holding only the
references and the blue-noise table, and Mesa's shader cache off); ``--warm-shaders`` keeps
them. Prints a row per entry and the median; ``--json`` keeps every figure with the machine's
load average beside them (a shared machine inflates every time).

    python -m oracle.bench.time_to_exit --json docs/figures/fail_fast.json
    python -m oracle.bench.time_to_exit --every 4 --json out/sample.json  # a deterministic sample
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from oracle.catalogues.mutation import Mutation
from oracle.catalogues.vpt_images import IMAGE_MUTATIONS
from oracle.catalogues.vpt_shaders import MUTATIONS, mutated_shader_dir
from vpt_common.cache import cache_root

TARGET_MEDIAN_SECONDS = 15.0


@dataclass
class ExitTime:
    """One catalogue entry's run: its exit code, seconds to exit and where it stopped."""

    name: str
    level: str  # "image" or "shader"
    fail_fast: bool
    exit_code: int
    seconds: float  # wall time of the process, start to exit
    stopped_at: str | None  # the scene or check that failed first
    steps_run: int  # scenes and checks judged before the process exited
    load_before: float  # 1-minute load average when it started
    note: str = ""


def catalogue() -> list[tuple[str, Mutation]]:
    """The whole defect catalogue, image level first, each half in its module's order."""
    return [("image", m) for m in IMAGE_MUTATIONS] + [("shader", m) for m in MUTATIONS]


def _stopped_at(report: dict[str, Any]) -> tuple[str | None, int]:
    scenes = report.get("scenes", [])
    checks = report.get("shader_checks_decisive", []) + report.get("shader_checks", [])
    stress = report.get("stress_cases", [])
    failed = ([f"validate:{s['name']}" for s in scenes if not s["passed"]]
              + [f"{c['module']}::{c['name']}" for c in checks if not c["passed"]]
              + [f"stress:{o['name']}" for o in stress if not o["passed"]])
    return (failed[0] if failed else None), len(scenes) + len(checks) + len(stress)


def cold_environment(cache: Path) -> dict[str, str]:
    """The environment of a first run on a new shader directory: the default cache's references
    and blue-noise tables linked into ``cache`` (they do not depend on the shaders), nothing
    compiled (SPIR-V, pipelines, test kernels), and Mesa's on-disk shader cache disabled."""
    default = cache_root()
    cache.mkdir(parents=True, exist_ok=True)
    for kept in [default / "reference", *default.glob("blue_noise_*.npy")]:
        if kept.exists():
            (cache / kept.name).symlink_to(kept)
    return {**os.environ, "VPT_CACHE_DIR": str(cache), "MESA_SHADER_CACHE_DISABLE": "true"}


def time_entry(level: str, m: Mutation, fail_fast: bool = True, timeout: float = 3600.0,
               extra: list[str] | None = None, cold: bool = True) -> ExitTime:
    """One entry: `vpt validate --shader-dir MUTANT [--fail-fast] --json` in a new process."""
    with mutated_shader_dir(m) as shaders, tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "v.json"
        cmd = [sys.executable, "-m", "oracle.cli.main", "validate", "--shader-dir", str(shaders),
               "--json", str(out), *(["--fail-fast"] if fail_fast else []), *(extra or [])]
        env = cold_environment(Path(tmp) / "cache") if cold else None
        load = os.getloadavg()[0]
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                                  check=False, env=env)
            code, note = proc.returncode, proc.stderr.strip().splitlines()[-1:] or [""]
        except subprocess.TimeoutExpired:
            code, note = -1, [f"still running after {timeout:g} s"]
        seconds = time.perf_counter() - t0
        stopped, steps = _stopped_at(json.loads(out.read_text())) if out.is_file() else (None, 0)
    return ExitTime(m.name, level, fail_fast, code, round(seconds, 2), stopped, steps,
                    round(load, 2), "" if code == 1 else note[0][-300:])


def summary(rows: list[ExitTime]) -> dict[str, Any]:
    caught = [r.seconds for r in rows if r.exit_code == 1]
    return {"entries": len(rows), "exit_1": len(caught),
            "median_seconds": statistics.median(r.seconds for r in rows) if rows else None,
            "max_seconds": max((r.seconds for r in rows), default=None),
            "target_median_seconds": TARGET_MEDIAN_SECONDS,
            "not_exit_1": [r.name for r in rows if r.exit_code != 1]}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m oracle.bench.time_to_exit",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--only", nargs="+", metavar="NAME", help="these catalogue entries only")
    p.add_argument("--every", type=int, default=1, metavar="K",
                   help="a deterministic sample: every K-th entry of the catalogue order")
    p.add_argument("--without", action="store_true",
                   help="also time each entry without --fail-fast (the whole corpus, battery "
                        "and stress cases: minutes per entry)")
    p.add_argument("--timeout", type=float, default=3600.0, help="seconds per run")
    p.add_argument("--warm-shaders", action="store_true",
                   help="keep compiled SPIR-V, pipelines and Mesa's shader cache between runs "
                        "(default: each run compiles its shader directory as a first run does)")
    p.add_argument("--json", type=Path, help="write every row and the summary")
    args = p.parse_args(argv)
    entries = catalogue()
    known = {m.name for _, m in entries}
    unknown = sorted(set(args.only or ()) - known)
    if unknown:
        p.error(f"--only: no catalogue entry named {', '.join(unknown)}")
    if args.every < 1:
        p.error("--every must be >= 1")
    chosen = [(lv, m) for i, (lv, m) in enumerate(entries)
              if (args.only is None or m.name in args.only) and i % args.every == 0]
    rows: list[ExitTime] = []
    for level, m in tqdm(chosen, desc="catalogue", file=sys.stderr):
        for ff in (True, False) if args.without else (True,):
            r = time_entry(level, m, ff, args.timeout, cold=not args.warm_shaders)
            rows.append(r)
            mode = "fail-fast" if ff else "full"
            print(f"{r.name:40s} {level:6s} {mode:9s} exit {r.exit_code:2d} {r.seconds:7.1f} s"
                  f"  {r.stopped_at or '-':40s} {r.steps_run:3d} step(s) "
                  f"load {r.load_before:.1f} {r.note}", flush=True)
    ff_rows = [r for r in rows if r.fail_fast]
    s = summary(ff_rows)
    print(f"--fail-fast: {s['exit_1']} of {s['entries']} exit 1; median {s['median_seconds']:.1f} s"
          f" (target <= {TARGET_MEDIAN_SECONDS:g} s), max {s['max_seconds']:.1f} s")
    not_run = sorted(known - {m.name for _, m in chosen})
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({
            "command": "python -m oracle.bench.time_to_exit " + " ".join(argv or sys.argv[1:]),
            "cores": os.cpu_count(), "cold_shaders": not args.warm_shaders, "summary": s,
            "summary_without": summary([r for r in rows if not r.fail_fast]) if args.without
            else None, "not_run": not_run, "rows": [asdict(r) for r in rows]}, indent=1) + "\n")
    return 0 if s["exit_1"] == s["entries"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
