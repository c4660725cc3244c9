"""The stress cases a shader change can break, run on a user's shader directory: what
`vpt validate --shader-dir` adds to the corpus and the battery (the extremes no validate scene
reaches). Its own module because it reads the case catalogue, which is built on
oracle.verdicts.stress.battery."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from oracle.stats.levels import LEVELS
from oracle.verdicts.stress.battery import (
    CaseOutcome,
    StressCase,
    per_test_alpha,
    run_case,
)
from oracle.verdicts.stress.cases import CASES

# Cases no shader can break: refused by the loader before any shader runs.
SHADER_INDEPENDENT = frozenset({"env_tiny_1x1_1x2"})


def shader_sensitive_cases(names: tuple[str, ...] | None = None) -> list[StressCase]:
    """The cases a shader change can break, in catalogue order: every case but the loader's
    refusals and the power demonstrations (an expected failure shows the battery's power on a
    firefly clamp the options set, whatever the shaders). These are the extremes no validate
    scene reaches (scales 1e-4 to 1e5, 10^4 frames, seeds near 2^32, 64 bounces, 10^6 dynamic
    range): `vpt validate --shader-dir` must run them too. ``names``: these only."""
    chosen = [c for c in CASES if c.name not in SHADER_INDEPENDENT and not c.expected_failure]
    if names is not None:
        unknown = sorted(set(names) - {c.name for c in chosen})
        if unknown:
            raise ValueError(f"not a shader-sensitive stress case: {', '.join(unknown)}")
        chosen = [c for c in chosen if c.name in names]
    return chosen


def run_shader_cases(shader_dir: Path | None, context: Any, work: Path,
                     battery_alpha: float = LEVELS["stress"].alpha, cache_dir: Path | None = None,
                     names: tuple[str, ...] | None = None, fail_fast: bool = False,
                     progress: Callable[[str], None] | None = None,
                     executor: Any = None) -> list[CaseOutcome]:
    """:func:`shader_sensitive_cases` on ``shader_dir`` at family-wise level ``battery_alpha``
    over their tests (Šidák), each case's scene written under ``work``. With ``fail_fast`` it
    returns at the first failing case (the level of the cases run is still at most the one
    stated: the share is fixed before any is run)."""
    cases = shader_sensitive_cases(names)
    alpha = per_test_alpha(battery_alpha, cases)
    outcomes: list[CaseOutcome] = []
    for case in cases:
        outcomes.append(run_case(case, work, alpha, context, cache_dir=cache_dir,
                                 shader_dir=shader_dir, progress=progress, executor=executor))
        if fail_fast and not outcomes[-1].passed:
            break
    return outcomes
