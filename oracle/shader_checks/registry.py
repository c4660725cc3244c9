"""The shader battery as a registry: every named check of a shader directory, and for each the
cheapest run that can reject a mutant of it (its companion). The names are the ids the mutation
catalogue's ``caught_by`` uses (oracle/catalogues/vpt_shaders.py), plus a few checks no catalogue
entry targets (strict variants, host-side alias-table checks, the large map).

A check is ``run(session) -> CheckResult`` (oracle/shader_checks/session.py computes what
several checks share once per shader directory). ``reject(session)`` runs the same test on a
mutant's session, stopping at the first failing point where the check scans points; it returns
a failing CheckResult when it rejects the mutant. Levels: each family's is read from the table
of oracle/stats/levels.py (`vpt levels`), Šidák-corrected within it as each check module
documents; a check's ``alpha`` is its family's entry there, the level it is judged at.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from oracle.shader_checks import brdf_checks, env_checks, mis_checks, mitsuba_albedo
from oracle.shader_checks import sampler_checks as sc
from oracle.shader_checks.chi2_grid import GridPoint, PointResult, full_grid
from oracle.shader_checks.chi2_grid import select as select_points
from oracle.shader_checks.session import ShaderSession, env_level
from oracle.stats.checks import CheckResult
from oracle.stats.levels import LEVELS

Run = Callable[[ShaderSession], CheckResult]
GROUPS = ("brdf", "albedo", "mis", "env", "sampler")
LOBES = ("diffuse", "specular", "combined")
ENV_COMPANION_MAP = "random_rotated"  # mutants are judged on this map (rotated, non-uniform)


@dataclass(frozen=True)
class ShaderCheck:
    name: str
    group: str  # one of GROUPS
    run: Run
    reject: Run | None  # None: no catalogue entry names this check
    alpha: float | None  # the family level of a statistical check; None: an exact/tolerance check
    # The result's ``worst`` is the family's smallest p-value, judged at details["level"] (the
    # Šidák share of alpha per test; alpha itself for a single test).
    p_value: bool = False


# ---- BRDF chi-square, normalisation, albedo ---------------------------------------------------
def _chi2_result(results: list[PointResult], lobe: str) -> CheckResult:
    bad = [r for r in results if not r.passed or r.dof < 1]
    p = min((r.p_value for r in results), default=float("nan"))
    lines = [f"{r.point.key}: p = {r.p_value:.3g} < {r.level:.3g} (statistic {r.statistic:.1f}, "
             f"dof {r.dof}) {'; '.join(r.notes)}; tables: {r.dump}" for r in bad]
    head = (f"{len(results) - len(bad)} of {len(results)} {lobe} points pass; smallest p "
            f"{p:.3g} (per-point level {results[0].level:.3g})" if results else "no points")
    return CheckResult(f"chi2_{lobe}", bool(results) and not bad,
                       "\n".join([head, *lines]), p, {"failing": [r.point.key for r in bad],
                                                     "level": results[0].level if results
                                                     else float("nan")})


def _until(s: ShaderSession, points: list[GridPoint], check: Callable[[list[PointResult]],
           CheckResult]) -> CheckResult:
    """Runs grid points (the session's, at the whole grid's level) until ``check`` of the
    results so far fails: that failing result, or the last passing one."""
    results: list[PointResult] = []
    res = CheckResult("empty", True, "no points")
    for p in points:
        results.append(s.point(p))
        res = check(results)
        if not res.passed:
            break
    return res


def _per_point(points: Iterable[GridPoint], check: Callable[[GridPoint], CheckResult]
               ) -> CheckResult:
    """``check`` point by point: the first failing result, or the last passing one."""
    res = CheckResult("empty", True, "no points")
    for p in points:
        res = check(p)
        if not res.passed:
            break
    return res


def _chi2(lobe: str) -> tuple[Run, Run]:
    def run(s: ShaderSession) -> CheckResult:
        return _chi2_result([r for r in s.grid if r.point.lobe == lobe], lobe)

    def reject(s: ShaderSession) -> CheckResult:
        results: list[PointResult] = []
        for p in select_points(full_grid(), lobe=lobe):  # up to the first failing point
            results.append(s.point(p))
            if not results[-1].passed or results[-1].dof < 1:
                break
        return _chi2_result(results, lobe)
    return run, reject


def _normalisation(lobe: str) -> tuple[Run, Run]:
    def run(s: ShaderSession) -> CheckResult:
        return brdf_checks.normalisation(s.grid, s.grid_config.samples, lobe)

    def reject(s: ShaderSession) -> CheckResult:
        return _until(s, select_points(full_grid(), lobe=lobe),
                      lambda rs: brdf_checks.normalisation(rs, s.grid_config.samples, lobe))
    return run, reject


def _albedo_mc_reject(s: ShaderSession) -> CheckResult:
    points = select_points(full_grid(), lobe="combined")
    return _until(s, points, lambda rs: brdf_checks.albedo_mc(rs, n_tests=len(points)))


def _albedo_bound_reject(s: ShaderSession) -> CheckResult:
    return _per_point(brdf_checks.albedo_points(), lambda p: brdf_checks.albedo_bound(
        {p: brdf_checks.albedo_quadrature(s.brdf, p, s.grid_config)}))


def _albedo_mitsuba(s: ShaderSession) -> CheckResult:
    return mitsuba_albedo.compare(s.albedos, mitsuba_albedo.plugin_albedos(), len(s.albedos))


def _albedo_mitsuba_reject(s: ShaderSession) -> CheckResult:
    plugin = mitsuba_albedo.plugin_albedos()
    return _per_point(brdf_checks.albedo_points(), lambda p: mitsuba_albedo.compare(
        {p: brdf_checks.albedo_quadrature(s.brdf, p, s.grid_config)}, plugin, len(plugin)))


# ---- MIS -------------------------------------------------------------------------------------
def _both(name: str, a: CheckResult, b: CheckResult) -> CheckResult:
    return CheckResult(name, a.passed and b.passed, f"{a.summary}; {b.summary}",
                       max(float(a.worst), float(b.worst)))


def _mis_weights_sum(s: ShaderSession) -> CheckResult:
    """The power heuristic on synthetic pdf pairs, and NEE + BRDF weights at the env samples."""
    return _both("mis_weights_sum", s.power_heuristic,
                 mis_checks.weights_sum_at_light(s.shading, s.well_conditioned))


def _mis_strict(s: ShaderSession) -> CheckResult:
    """The NEE pdfs and the weights' sum at every shading point, poles and row edges included."""
    everywhere = np.ones(len(s.shading["light"]), dtype=bool)
    return _both("mis_strict", mis_checks.nee_pdfs(s.shading, everywhere),
                 mis_checks.weights_sum_at_light(s.shading, everywhere))


# ---- environment sampling ------------------------------------------------------------------------
def _over_maps(name: str, p_value: bool) -> Run:
    """``name``'s result on every map: one result, failing if any map fails."""
    def run(s: ShaderSession) -> CheckResult:
        per = {m: s.env_map(m)[name] for m in env_checks.sampling_maps()}
        fails = [m for m, r in per.items() if not r.passed]
        worsts = [float(r.worst) for r in per.values()]
        worst = min(worsts) if p_value else max(worsts)
        lines = [f"{m}: {r.summary}" for m, r in per.items() if not r.passed]
        return CheckResult(name, not fails, "\n".join(
            [f"{len(per) - len(fails)} of {len(per)} maps pass; failing: {fails}", *lines]),
            worst, {"failing": fails, **({"level": env_level()} if p_value else {})})
    return run


def _on_companion_map(name: str) -> Run:
    return lambda s: s.env_map(ENV_COMPANION_MAP)[name]


def _huge_alias(s: ShaderSession) -> CheckResult:
    table, weights, seconds = s.huge_map
    res = env_checks.check_implied_pmf(table, weights)
    res.details["build_seconds"] = seconds
    return CheckResult("env_huge_alias_pmf", res.passed,
                       f"8192 x 4096 map, host table built in {seconds:.2f} s: {res.summary}",
                       res.worst, res.details)


def _sampler(f: Callable) -> Run:
    return lambda s: f(s.random)


def _build() -> dict[str, ShaderCheck]:
    checks: list[ShaderCheck] = []
    for lobe in LOBES:
        run, reject = _chi2(lobe)
        checks.append(ShaderCheck(f"chi2_{lobe}", "brdf", run, reject,
                                  LEVELS["chi2_grid"].alpha, True))
    for lobe in LOBES:
        run, reject = _normalisation(lobe)
        checks.append(ShaderCheck(f"normalisation_{lobe}", "brdf", run, reject, None))
    pdf, weight = (lambda s: s.pointwise[0]), (lambda s: s.pointwise[1])
    checks += [
        ShaderCheck("pointwise_pdf", "brdf", pdf, pdf, None),
        ShaderCheck("pointwise_weight", "brdf", weight, weight, None),
        ShaderCheck("albedo_mc", "albedo", lambda s: brdf_checks.albedo_mc(s.grid),
                    _albedo_mc_reject, LEVELS["brdf_albedo"].alpha),
        ShaderCheck("albedo_bound", "albedo", lambda s: brdf_checks.albedo_bound(s.albedos),
                    _albedo_bound_reject, None),
        ShaderCheck("albedo_mitsuba", "albedo", _albedo_mitsuba, _albedo_mitsuba_reject,
                    LEVELS["brdf_albedo"].alpha),
        ShaderCheck("mis_weights_sum", "mis", _mis_weights_sum, _mis_weights_sum, None),
        ShaderCheck("mis_nee_pdfs", "mis", lambda s: mis_checks.nee_pdfs(
            s.shading, s.well_conditioned), lambda s: mis_checks.nee_pdfs(
            s.shading, s.well_conditioned), None),
        ShaderCheck("mis_continuation", "mis", lambda s: mis_checks.continuation(s.shading),
                    lambda s: mis_checks.continuation(s.shading), None),
        ShaderCheck("mis_strict", "mis", _mis_strict, None, None),
        ShaderCheck("alias_pmf", "env", _over_maps("alias_pmf", False), None, None),
    ]
    for name, is_p in (("env_chi2_texel", True), ("env_chi2_direction", True),
                       ("env_pdf_normalisation", False), ("env_pointwise", False)):
        checks.append(ShaderCheck(name, "env", _over_maps(name, is_p), _on_companion_map(name),
                                  LEVELS["env"].alpha if is_p else None, is_p))
    checks += [
        ShaderCheck("env_lookup_precision", "env", _over_maps("env_lookup_precision", False),
                    None, None),
        ShaderCheck("env_huge_alias_pmf", "env", _huge_alias, None, None),
        ShaderCheck("env_huge_chi2_texel", "env", lambda s: s.huge_map_chi2(), None,
                    LEVELS["env"].alpha, True),
        ShaderCheck("sampler_uniformity_pixels", "sampler", _sampler(sc.uniformity_pixels),
                    _sampler(sc.uniformity_pixels), LEVELS["sampler"].alpha, True),
        ShaderCheck("sampler_uniformity_frames", "sampler", _sampler(sc.uniformity_frames),
                    _sampler(sc.uniformity_frames), LEVELS["sampler"].alpha, True),
        ShaderCheck("sampler_range", "sampler", _sampler(sc.value_range),
                    _sampler(sc.value_range), None),
        ShaderCheck("sobol_exact", "sampler", _sampler(sc.sobol_exact), _sampler(sc.sobol_exact),
                    None),
        ShaderCheck("sampler_renderer_sequence", "sampler", _sampler(
            lambda k: sc.uniformity_frames(k, sequences=("renderer",))), None,
            LEVELS["sampler"].alpha, True),
    ]
    return {c.name: c for c in checks}


CHECKS: dict[str, ShaderCheck] = _build()
# The ids the catalogue may name in caught_by: the checks with a companion.
COMPANION_IDS = frozenset(n for n, c in CHECKS.items() if c.reject is not None)


def select(names: Iterable[str] | None) -> list[ShaderCheck]:
    """Check and group names (GROUPS, or "all") to the checks they name, in registry order.
    None or empty: all. Raises ValueError naming the unknown ones."""
    names = list(names or ["all"])
    unknown = [n for n in names if n not in CHECKS and n not in GROUPS and n != "all"]
    if unknown:
        raise ValueError(f"no shader check or group named {', '.join(unknown)} (groups: "
                         f"{', '.join(GROUPS)}, all; checks: {', '.join(CHECKS)})")
    wanted = set(names)
    return [c for c in CHECKS.values()
            if "all" in wanted or c.name in wanted or c.group in wanted]
