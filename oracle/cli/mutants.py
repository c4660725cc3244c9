"""`vpt mutants`: the defect catalogue run through the battery — every deliberate shader bug must
be caught, and the clean shaders must pass the same checks.

Image-level entries (oracle/catalogues/vpt_images.py) go through `vpt validate` on the
scenes they name; shader-level entries (oracle/catalogues/vpt_shaders.py) through their named
shader checks (oracle/shader_checks/registry.py, the companions CI runs); loader entries
(oracle/catalogues/loader.py, `--level loader`, not part of `both`) through the loader
checks they name, closed forms that `vpt validate` cannot see. Exit status 0 when every defect is
caught and the clean shaders (clean loader) pass, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from oracle.catalogues.loader import LOADER_MUTATIONS
from oracle.catalogues.vpt_images import IMAGE_MUTATIONS
from oracle.catalogues.vpt_shaders import MUTATIONS
from oracle.cli.common import add_executor_options, open_executor, require, write_json
from oracle.cli.output_paths import check_output_file
from oracle.stats.levels import LEVELS
from oracle.verdicts.image.mutants import (
    MutantResult,
    loader_clean,
    run_loader_mutant,
    run_mutant,
    scenes_of,
    validate_clean,
)
from oracle.verdicts.image.validate import ValidateOptions, corpus, scene_alpha
from oracle.verdicts.shader_battery import run_battery
from scenes.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "mutants",
        help="run the defect catalogue: every deliberate shader bug must be caught",
        description=__doc__.splitlines()[0],
    )
    p.add_argument("--level", choices=("image", "shader", "both", "loader"), default="both",
                   help="image and shader catalogues (both, the default), or the loader's")
    p.add_argument("--only", nargs="*", metavar="NAME", help="these catalogue entries only")
    p.add_argument("--json", type=Path, help="write the table")
    add_executor_options(p)
    p.set_defaults(handler=run)


def _row(r: MutantResult) -> str:
    caught = r.caught_by or "NOT CAUGHT"
    return f"{r.name:34s} {r.file:30s} {caught:34s} p = {r.p_value:9.3g}  {r.seconds:6.1f} s"


def _shader_level(names: set[str] | None) -> tuple[list[MutantResult], bool]:
    # the clean shaders must pass what the chosen entries are judged by (all of it without --only)
    named = sorted({c for m in MUTATIONS if names is not None and m.name in names
                    for c in m.caught_by})
    if names is not None and not named:  # --only names image-level entries alone
        return [], True
    companions = run_battery(None, companions=True, mutations=names)
    clean = run_battery(None, named if names is not None else None)
    results = []
    for m in MUTATIONS:
        if names is not None and m.name not in names:
            continue
        hits = [c for c in companions if c.name.endswith(f"[{m.name}]")]
        caught = [c for c in hits if c.passed]
        first = min(caught, key=lambda c: c.seconds) if caught else None
        results.append(MutantResult(
            m.name, m.file, m.description,
            f"{first.module}::{first.name.split('[')[0]}" if first else None,
            float("nan"),  # the shader checks report their own statistic, not one p-value
            first.seconds if first else sum(c.seconds for c in hits),
            [f"{c.module}::{c.name}" for c in hits],
        ))
    return results, bool(clean) and all(c.passed for c in clean)


def run(args: argparse.Namespace) -> int:
    known = {m.name for m in (*MUTATIONS, *IMAGE_MUTATIONS, *LOADER_MUTATIONS)}
    unknown = sorted(set(args.only or ()) - known)
    if unknown:
        raise InputError(None, f"--only: no catalogue entry named {', '.join(unknown)}")
    if args.json is not None:
        check_output_file(args.json, "--json")
    if args.level in ("image", "both"):
        require("mitsuba", "vpt mutants")
    from vulkan_pt.renderer import open_context

    names = set(args.only) if args.only else None
    start = time.perf_counter()
    results: list[MutantResult] = []
    clean: dict[str, Any] = {}
    if args.level in ("image", "both"):
        context = open_context("lavapipe")
        alpha = scene_alpha(LEVELS["image"].alpha, len(corpus()))
        opts = ValidateOptions(executor=open_executor(args, context))
        chosen = tuple(m for m in IMAGE_MUTATIONS if names is None or m.name in names)
        clean["image"] = validate_clean(scenes_of(chosen), alpha, opts, context)
        for m in chosen:
            r = run_mutant(m, alpha, opts, context,
                           progress=lambda s: print(f"  {s}", file=sys.stderr, flush=True))
            results.append(r)
            print(_row(r), flush=True)
    if args.level in ("shader", "both"):
        shader_results, clean_ok = _shader_level(names)
        clean["shader"] = clean_ok
        for r in shader_results:
            results.append(r)
            print(_row(r), flush=True)
    if args.level == "loader":
        chosen_loader = tuple(m for m in LOADER_MUTATIONS if names is None or m.name in names)
        clean["loader"] = loader_clean(chosen_loader)
        for m in chosen_loader:
            results.append(run_loader_mutant(m))
            print(_row(results[-1]), flush=True)
    missed = [r.name for r in results if r.caught_by is None]
    clean_ok = all(all(v.values()) if isinstance(v, dict) else v for v in clean.values())
    seconds = time.perf_counter() - start
    files = sorted({r.file for r in results})
    kind, clean_name = ("loader", "loader passes") if args.level == "loader" else (
        "shader", "shaders pass")
    print(f"{len(results) - len(missed)} of {len(results)} defects caught, in {len(files)} "
          f"{kind} files; clean {clean_name if clean_ok else clean_name.split()[0] + ' FAIL'}; "
          f"{seconds:.0f} s")
    if missed:
        print("not caught: " + ", ".join(missed))
    if args.json is not None:
        write_json(args.json, {"seconds": seconds, "clean": clean, "files": files,
                               "mutants": [r.to_json() for r in results]})
    return 0 if not missed and clean_ok and results else 1
