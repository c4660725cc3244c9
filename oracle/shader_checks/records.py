"""The MIS and environment-sampling checks run outside pytest, as JSON-ready records for
`vpt checks` and the report's index page. Same functions, maps, sample counts and levels as
tests/vulkan_pt/shader_stats/test_mis_weights.py and test_env_sampling.py, so a record and the
CI test it mirrors reach the same verdict on the same shaders."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from oracle.shader_checks import env_checks, mis_checks
from oracle.stats.checks import CheckResult
from oracle.stats.corrections import sidak
from vulkan_pt.harness.kernels import EnvKernels, EnvTable, MisKernels, ShadingMisKernels

ENV_SAMPLES = 1_000_000  # per map, as the CI test
ENV_ALPHA = 0.01  # per test family, Šidák over the maps, as the CI test


@dataclass
class CheckRecord:
    group: str  # "mis" or "env"
    case: str  # the map, or the point set of the MIS checks
    result: CheckResult
    seconds: float

    def to_json(self) -> dict[str, Any]:
        r = self.result
        worst = float(r.worst)
        return {"group": self.group, "case": self.case, "name": r.name,
                "passed": bool(r.passed), "worst": worst if math.isfinite(worst) else None,
                "summary": r.summary, "seconds": self.seconds}


def mis_records(ctx: Any, shader_dir: Path | None) -> list[CheckRecord]:
    """The power heuristic, and the NEE / miss / continuation code on 200k shading points."""
    out = []
    t0 = time.perf_counter()
    out.append(CheckRecord("mis", "pdf pairs 1e-30..1e30",
                           mis_checks.power_heuristic_sum(MisKernels(ctx, shader_dir)),
                           time.perf_counter() - t0))
    t0 = time.perf_counter()
    table = mis_checks.mis_env_table()
    shading = mis_checks.run_shading(ShadingMisKernels(ctx, table, shader_dir))
    seconds = time.perf_counter() - t0
    mask = mis_checks.well_conditioned(shading, table)
    for result in (mis_checks.weights_sum_at_light(shading, mask),
                   mis_checks.nee_pdfs(shading, mask),
                   mis_checks.continuation(shading)):
        out.append(CheckRecord("mis", "200k shading points", result, seconds))
    return out


def env_records(ctx: Any, shader_dir: Path | None, samples: int = ENV_SAMPLES,
                progress: Callable[[str], None] | None = None
                ) -> tuple[list[CheckRecord], float]:
    """Per map: the alias table's implied pmf, texel and direction chi-square, the pdf's
    integral and the pointwise pdf; and the per-map level they were judged at."""
    maps = env_checks.sampling_maps()
    level = sidak(ENV_ALPHA, len(maps))
    out = []
    for name, (pixels, rotation, scale, sub) in maps.items():
        t0 = time.perf_counter()
        table = EnvTable.from_pixels(pixels, rotation, scale)
        weights = env_checks.texel_weights(pixels)
        implied = env_checks.check_implied_pmf(table, weights)
        kernels = EnvKernels(ctx, table, shader_dir)
        drawn = env_checks.draw(kernels, samples, 1)
        direction = env_checks.direction_chi2(kernels, drawn, level, sub=sub)
        results = (implied, env_checks.texel_chi2(drawn, table, weights, level),
                   direction.chi2, direction.integral, env_checks.pointwise(kernels, drawn))
        seconds = (time.perf_counter() - t0) / len(results)
        out += [CheckRecord("env", name, r, seconds) for r in results]
        if progress is not None:
            progress(f"env {name}: " + ", ".join(
                f"{r.name} {'ok' if r.passed else 'FAILED'}" for r in results))
    return out, level


def all_records(ctx: Any, shader_dir: Path | None, samples: int = ENV_SAMPLES,
                progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    env, env_level = env_records(ctx, shader_dir, samples, progress)
    records = mis_records(ctx, shader_dir) + env
    return {
        "passed": all(bool(r.result.passed) for r in records),
        "env_samples": samples,
        "env_alpha": ENV_ALPHA,
        "env_level": env_level,
        "shader_dir": str(shader_dir) if shader_dir is not None else "built-in",
        "checks": [r.to_json() for r in records],
    }
