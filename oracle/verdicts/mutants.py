"""`vpt mutants`' engine: every image-level catalogue entry run through `vpt validate` on the
scenes it names, at the CI scene level; the defect is caught on the first scene that fails.
The clean shaders are validated the same way on every scene the catalogue names, so a pass of
the catalogue means: clean passes, every mutant fails."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from oracle.verdicts.validate import SCENES_DIR, ValidateOptions, validate_scene
from vulkan_pt.harness.mutations import Mutation, mutated_shader_dir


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
    return {s: validate_scene(SCENES_DIR / f"{s}.json", alpha, opts, context).passed
            for s in scenes}


