"""The MIS and environment-sampling checks as JSON-ready records for `vpt checks` and the
report's index page: the very session products the shader battery's registry judges (same
functions, maps, sample counts and levels), so a record and the CI test it mirrors reach the
same verdict on the same shaders."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from oracle.shader_checks import env_checks, mis_checks
from oracle.shader_checks.session import ENV_SAMPLES, ShaderSession, env_level
from oracle.stats.checks import CheckResult
from oracle.stats.levels import LEVELS

# The per-map results a record lists (the strict lookup variant is the battery's alone).
ENV_RECORDED = ("alias_pmf", "env_chi2_texel", "env_chi2_direction", "env_pdf_normalisation",
                "env_pointwise")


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
    session = ShaderSession(ctx, shader_dir)
    t0 = time.perf_counter()
    out = [CheckRecord("mis", "pdf pairs 1e-30..1e30", session.power_heuristic,
                       time.perf_counter() - t0)]
    t0 = time.perf_counter()
    shading, mask = session.shading, session.well_conditioned
    seconds = time.perf_counter() - t0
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
    session = ShaderSession(ctx, shader_dir, env_samples=samples)
    out = []
    for name in env_checks.sampling_maps():
        per_map = session.env_map(name)
        results = [per_map[k] for k in ENV_RECORDED]
        seconds = session.env_seconds[name] / len(results)
        out += [CheckRecord("env", name, r, seconds) for r in results]
        if progress is not None:
            progress(f"env {name}: " + ", ".join(
                f"{r.name} {'ok' if r.passed else 'FAILED'}" for r in results))
    return out, env_level()


def all_records(ctx: Any, shader_dir: Path | None, samples: int = ENV_SAMPLES,
                progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    env, env_level = env_records(ctx, shader_dir, samples, progress)
    records = mis_records(ctx, shader_dir) + env
    return {
        "passed": all(bool(r.result.passed) for r in records),
        "env_samples": samples,
        "env_alpha": LEVELS["env"].alpha,
        "env_level": env_level,
        "shader_dir": str(shader_dir) if shader_dir is not None else "built-in",
        "checks": [r.to_json() for r in records],
    }
