"""`vpt mutants`' verdict code: every image-level catalogue entry run through `vpt validate` on the
scenes it names, at the CI scene level; the defect is caught on the first scene that fails.
Loader entries run through the loader checks they name (below).
The clean shaders are validated the same way on every scene the catalogue names, so a pass of
the catalogue means: clean passes, every mutant fails."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from oracle.catalogues.loader import mutated_scenes
from oracle.catalogues.mutation import Mutation
from oracle.catalogues.vpt_shaders import mutated_shader_dir
from oracle.verdicts.image.validate import (
    SCENES_DIR,
    ValidateOptions,
    validate_scene,
    validate_scenes,
)


@dataclass
class MutantResult:
    name: str
    file: str
    description: str
    caught_by: str | None  # the first check that rejected it
    p_value: float  # of that check (or the largest p-value tried, when not caught)
    seconds: float  # to detection, or spent trying
    tried: list[str]

    def to_json(self) -> dict[str, Any]:
        return self.__dict__.copy()


def scenes_of(mutations: tuple[Mutation, ...]) -> list[str]:
    names: list[str] = []
    for m in mutations:
        for check in m.caught_by:
            scene = check.removeprefix("validate:")
            if scene not in names:
                names.append(scene)
    return names


def run_mutant(m: Mutation, alpha: float, opts: ValidateOptions, context: Any,
               progress: Callable[[str], None] | None = None) -> MutantResult:
    say = progress or (lambda _m: None)
    start = time.perf_counter()
    tried: list[str] = []
    largest_p = 0.0
    with mutated_shader_dir(m, source=opts.shader_dir) as shader_dir:
        for check in m.caught_by:
            scene = check.removeprefix("validate:")
            tried.append(check)
            report = validate_scene(SCENES_DIR / f"{scene}.json", alpha,
                                    replace(opts, shader_dir=shader_dir), context)
            say(f"{m.name} on {scene}: {'caught' if not report.passed else 'passed'} "
                f"(p = {report.verdict.p_value:.3g})")
            if not report.passed:
                return MutantResult(m.name, m.file, m.description, check,
                                    report.verdict.p_value, time.perf_counter() - start, tried)
            largest_p = max(largest_p, report.verdict.p_value)
    return MutantResult(m.name, m.file, m.description, None, largest_p,
                        time.perf_counter() - start, tried)


def validate_clean(scenes: list[str], alpha: float, opts: ValidateOptions,
                   context: Any) -> dict[str, bool]:
    reports = validate_scenes([SCENES_DIR / f"{s}.json" for s in scenes], alpha, opts, context)
    return {s: r.passed for s, r in zip(scenes, reports, strict=True)}




# ---- the loader catalogue (oracle/catalogues/loader.py) ------------------------------------
# Each entry is applied to a copy of the `scenes` package and its named loader checks run in a
# process of their own that imports that copy (oracle/verdicts/loader/runner.py); the defect is
# caught by every check that fails. The clean package must pass the same checks.


def run_loader_checks(parent: Path, checks: list[str]) -> dict[str, dict[str, Any]]:
    """The named checks against the ``scenes`` package under ``parent``: check -> outcome."""
    proc = subprocess.run(
        [sys.executable, "-m", "oracle.verdicts.loader.runner", str(parent), *checks],
        capture_output=True, text=True, cwd=parent, check=False)
    outcomes = {}
    for line in proc.stdout.splitlines():
        if line.startswith("{"):
            row = json.loads(line)
            outcomes[row["check"]] = row
    for check in checks:  # a crash before a check printed: that check failed
        outcomes.setdefault(check, {"check": check, "passed": False,
                                    "note": f"runner exited {proc.returncode}: "
                                            f"{proc.stderr.strip()[-300:]}"})
    return outcomes


def run_loader_mutant(m: Mutation) -> MutantResult:
    start = time.perf_counter()
    with mutated_scenes(m) as parent:
        outcomes = run_loader_checks(parent, list(m.caught_by))
    caught = [c for c in m.caught_by if not outcomes[c]["passed"]]
    return MutantResult(m.name, m.file, m.description, ", ".join(caught) or None,
                        float("nan"), time.perf_counter() - start,
                        [f"{c}: {'caught' if not outcomes[c]['passed'] else 'passed'} "
                         f"({outcomes[c]['note']})" for c in m.caught_by])


def loader_clean(mutations: tuple[Mutation, ...]) -> dict[str, bool]:
    """Every check the entries name, on an unmodified copy of the package."""
    checks = list(dict.fromkeys(c for m in mutations for c in m.caught_by))
    with mutated_scenes() as parent:
        outcomes = run_loader_checks(parent, checks)
    return {c: bool(outcomes[c]["passed"]) for c in checks}
