"""The shader-level battery run on a shader directory, from library code: the checks of
oracle/shader_checks/registry.py (chi-square grid, pointwise pdf and weight, normalisation,
albedo against the Mitsuba plugin, MIS, alias table and env pdf, sampler), the very functions
the CI tests of the shader checks call and assert on.

Two modes: the checks on the shaders (``companions=False``), or the catalogue's companions
(each mutation of oracle/catalogues/vpt_shaders.py applied to a copy of the shaders, and every
selected check it names run on it: the companion passes when its check rejects the mutant).
"""

from __future__ import annotations

import math
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from oracle.catalogues.vpt_shaders import MUTATIONS, mutated_shader_dir
from oracle.shader_checks.mitsuba_albedo import PluginUnavailableError
from oracle.shader_checks.registry import ShaderCheck, select
from oracle.shader_checks.session import ShaderSession
from oracle.stats.checks import CheckResult


@dataclass
class ShaderCheckResult:
    """One check's verdict on one shader directory (or one companion's on one mutant)."""
    name: str  # the check, e.g. chi2_diffuse; a companion: chi2_diffuse_rejects[MUTANT]
    module: str  # the check's group: brdf, albedo, mis, env, sampler
    passed: bool  # a companion passes when its check rejected the mutant
    seconds: float  # this check's own time; shared work (the grid, a map) counts in its first
    message: str
    statistic: float | None = None  # the check's headline figure (worst error, smallest p...)
    p_value: float | None = None  # the family's smallest p-value, for checks that have one
    level: float | None = None  # the per-test level that p-value is held to (Šidák share)
    alpha: float | None = None  # the family level of a statistical check (None: a tolerance)
    mutant: str | None = None  # companions: the catalogue entry applied
    # The check's stopping form (its companion's test, up to the first failing point or on one
    # map, at the same per-test level): a failure is the check's failure, a pass is not its pass.
    decisive: bool = False

    def to_json(self) -> dict[str, Any]:
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in asdict(self).items()}


def _result(check: ShaderCheck, run: Callable[[], CheckResult], companion_of: str | None,
            decisive: bool = False) -> ShaderCheckResult:
    t0 = time.perf_counter()
    try:
        res = run()
    except PluginUnavailableError as e:  # the albedo cross-check cannot run: not a pass
        res = CheckResult(check.name, False, f"unavailable: {e}")
    except Exception as e:  # a user's shaders that do not compile fail the check, loudly
        res = CheckResult(check.name, False, f"error: {type(e).__name__}: {e}")
    worst = float(res.worst)
    p = worst if check.p_value and math.isfinite(worst) else None
    level = float(res.details.get("level", check.alpha)) if p is not None else None
    passed = bool(res.passed) if companion_of is None else not res.passed
    name = check.name if companion_of is None else f"{check.name}_rejects[{companion_of}]"
    message = res.summary if companion_of is None else (
        f"{'rejected' if passed else 'NOT rejected'}: {res.summary}")
    return ShaderCheckResult(name, check.group, passed, time.perf_counter() - t0, message,
                             worst if math.isfinite(worst) else None, p, level, check.alpha,
                             companion_of, decisive)


class BatteryRun:
    """The battery on one shader directory, one check at a time, sharing one session: what
    `vpt validate --shader-dir --fail-fast` interleaves with the scenes. ``decisive(name)`` runs
    a check's stopping form (registry ``reject``: the same test at the same per-test level on
    the first points or maps, stopping at the first failing one; the check itself where it has
    none), so its failure fails the check; ``full(checks)`` is run_battery's verdict, reusing
    what the decisive runs computed (grid points, maps)."""

    def __init__(self, shader_dir: Path | None, context: Any, dump_dir: Path | None = None
                 ) -> None:
        self.session = ShaderSession(context, shader_dir, dump_dir)

    def decisive(self, name: str) -> ShaderCheckResult:
        check = select([name])[0]
        form = check.reject or check.run
        return _result(check, lambda: form(self.session), None,
                       decisive=check.reject is not None)

    def full(self, checks: Iterable[str] | None = None, progress: bool = True
             ) -> list[ShaderCheckResult]:
        bar = dict(file=sys.stderr, disable=None if progress else True, leave=False)
        return [_result(c, lambda c=c: c.run(self.session), None)
                for c in tqdm(select(checks), desc="shader checks", **bar)]


def run_battery(shader_dir: Path | None, checks: Iterable[str] | None = None, *,
                companions: bool = False, mutations: Iterable[str] | None = None,
                context: Any = None, dump_dir: Path | None = None, progress: bool = True
                ) -> list[ShaderCheckResult]:
    """The checks named by ``checks`` (names or groups, registry.select; None: all) on
    ``shader_dir`` (None: the built-in shaders); with ``companions``, their companions on the
    catalogue's mutants of it (those named in ``mutations``; None: all). ``context``: a
    Vulkan context (default: lavapipe). Raises ValueError for an unknown check name."""
    chosen = select(checks)
    if context is None:
        from vulkan_pt.renderer import open_context

        context = open_context("lavapipe")
    bar = dict(file=sys.stderr, disable=None if progress else True, leave=False)
    if not companions:
        session = ShaderSession(context, shader_dir, dump_dir)
        return [_result(c, lambda c=c: c.run(session), None)
                for c in tqdm(chosen, desc="shader checks", **bar)]
    by_name = {c.name: c for c in chosen if c.reject is not None}
    plan = [(m, [by_name[n] for n in m.caught_by if n in by_name]) for m in MUTATIONS]
    wanted = None if mutations is None else set(mutations)
    plan = [(m, cs) for m, cs in plan if cs and (wanted is None or m.name in wanted)]
    out = []
    # Each mutant is a new shader directory: its kernel staging and SPIR-V go to a scratch cache
    # root, passed down, so none of them stays in the user's cache.
    with tempfile.TemporaryDirectory(prefix="vpt-mutants-") as scratch:
        for m, cs in tqdm(plan, desc="catalogue mutants", **bar):
            with mutated_shader_dir(m, source=shader_dir) as d:
                session = ShaderSession(context, d, cache=Path(scratch))
                out += [_result(c, lambda c=c, s=session: c.reject(s), m.name) for c in cs]
    return out
