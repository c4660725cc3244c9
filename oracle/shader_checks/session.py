"""What several shader checks of one shader directory read, computed on first use and kept for
the others: the kernels, the BRDF grid and albedos, the pointwise pair, each environment map's
results, the MIS shading points. One session per shader directory and Vulkan context; the
sample counts, seeds and levels are the checks' own (one definition for CI, `vpt validate
--shader-dir` and `vpt checks`)."""

from __future__ import annotations

import time
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from oracle.shader_checks import brdf_checks, env_checks, mis_checks
from oracle.shader_checks.chi2_grid import GridConfig, GridPoint, PointResult, full_grid, run_point
from oracle.stats.checks import CheckResult
from oracle.stats.corrections import sidak
from oracle.stats.levels import LEVELS
from vulkan_pt.harness.kernels import (
    BrdfKernels,
    EnvKernels,
    EnvTable,
    MisKernels,
    RandomKernels,
    ShadingMisKernels,
)

ENV_SAMPLES = 1_000_000  # GLSL samples per environment map
HUGE_MAP = (4096, 8192)  # the large-map case: height, width
HUGE_MAP_SAMPLES = 4_000_000
HUGE_MAP_BLOCK = (64, 128)  # texel blocks of its chi-square


def env_level() -> float:
    """The per-map level of the env chi-square tests."""
    return sidak(LEVELS["env"].alpha, len(env_checks.sampling_maps()))


class ShaderSession:
    def __init__(self, ctx: Any, shader_dir: Path | None, dump_dir: Path | None = None,
                 env_samples: int = ENV_SAMPLES, cache: Path | None = None) -> None:
        """``shader_dir`` None: the built-in shaders. ``dump_dir``: where failing chi-square
        points write their tables (None: nowhere). ``cache``: the cache root the kernels stage
        and compile under (None: the user's; the catalogue's mutants pass a scratch folder)."""
        self.ctx = ctx
        self.shader_dir = shader_dir
        self.cache = cache
        self.env_samples = env_samples
        self.grid_config = GridConfig(n_tests=len(full_grid()), dump_dir=dump_dir)
        self._env: dict[str, dict[str, CheckResult]] = {}
        self._points: dict[GridPoint, PointResult] = {}
        self.env_seconds: dict[str, float] = {}

    # ---- BRDF -------------------------------------------------------------------------------
    @cached_property
    def brdf(self) -> BrdfKernels:
        return BrdfKernels(self.ctx, self.shader_dir, cache=self.cache)

    def point(self, p: GridPoint) -> PointResult:
        """One grid point at the whole grid's Šidák level, run once per session: a check that
        stops at its first failing point (the companions, --fail-fast) and the whole grid share
        it (each point's samples are seeded by the point, so the result is the same either way)."""
        if p not in self._points:
            level = sidak(self.grid_config.alpha, len(full_grid()))
            self._points[p] = run_point(self.brdf, p, self.grid_config, level)
        return self._points[p]

    @cached_property
    def grid(self) -> list[PointResult]:
        """The whole chi-square grid, once: chi-square, normalisation and albedo read it."""
        return [self.point(p) for p in full_grid()]

    @cached_property
    def albedos(self) -> dict[GridPoint, np.ndarray]:
        """Quadrature albedos at the albedo points, reusing the grid's where it has them."""
        known = {r.point: np.asarray(r.albedo) for r in self.grid if r.albedo is not None}
        return {p: known[p] if p in known else
                brdf_checks.albedo_quadrature(self.brdf, p, self.grid_config)
                for p in brdf_checks.albedo_points()}

    @cached_property
    def pointwise(self) -> tuple[CheckResult, CheckResult]:
        """(pdf, weight) consistency of brdf_sample over the grid's and random materials."""
        return brdf_checks.pointwise(self.brdf, brdf_checks.pointwise_cases())

    # ---- sampler and MIS -------------------------------------------------------------------
    @cached_property
    def random(self) -> RandomKernels:
        return RandomKernels(self.ctx, self.shader_dir, cache=self.cache)

    @cached_property
    def power_heuristic(self) -> CheckResult:
        return mis_checks.power_heuristic_sum(MisKernels(self.ctx, self.shader_dir,
                                                        cache=self.cache))

    @cached_property
    def mis_table(self) -> EnvTable:
        return mis_checks.mis_env_table()

    @cached_property
    def shading(self) -> dict[str, np.ndarray]:
        """The closest-hit's NEE, continuation and miss code at 200k random shading points."""
        return mis_checks.run_shading(ShadingMisKernels(self.ctx, self.mis_table,
                                                        self.shader_dir, cache=self.cache))

    @cached_property
    def well_conditioned(self) -> np.ndarray:
        return mis_checks.well_conditioned(self.shading, self.mis_table)

    # ---- environment sampling ----------------------------------------------------------------
    def env_map(self, name: str) -> dict[str, CheckResult]:
        """One map of env_checks.sampling_maps(): the alias table's implied pmf, texel and
        direction chi-square, the pdf's integral, the pointwise pdf and its strict variant
        (every direction), keyed by check name; ``env_seconds[name]`` is the map's time."""
        if name not in self._env:
            t0 = time.perf_counter()
            pixels, rotation, scale, sub = env_checks.sampling_maps()[name]
            table = EnvTable.from_pixels(pixels, rotation, scale)
            weights = env_checks.texel_weights(pixels)
            kernels = EnvKernels(self.ctx, table, self.shader_dir, cache=self.cache)
            drawn = env_checks.draw(kernels, self.env_samples, 1)
            level = env_level()
            direction = env_checks.direction_chi2(kernels, drawn, level, sub=sub)
            results = (env_checks.check_implied_pmf(table, weights),
                       env_checks.texel_chi2(drawn, table, weights, level),
                       direction.chi2, direction.integral, env_checks.pointwise(kernels, drawn),
                       env_checks.pointwise(kernels, drawn, strict=True))
            self._env[name] = {r.name: r for r in results}
            self.env_seconds[name] = time.perf_counter() - t0
        return self._env[name]

    @cached_property
    def huge_map(self) -> tuple[EnvTable, np.ndarray, float]:
        """A random 8192 x 4096 map with a sun: its table, texel weights and the seconds the
        host took to build the table."""
        rng = np.random.default_rng(5)
        px = rng.random((*HUGE_MAP, 3), dtype=np.float32)
        px[100:110, 2000:2010] = 5000.0  # a sun
        weights = env_checks.texel_weights(px)
        t0 = time.perf_counter()
        table = EnvTable.from_weights(weights)
        return table, weights, time.perf_counter() - t0

    def huge_map_chi2(self) -> CheckResult:
        """4M GLSL samples of the 33.5M-texel table, chi-square over 64 x 128-texel blocks."""
        table, weights, _ = self.huge_map
        samples = env_checks.draw(EnvKernels(self.ctx, table, self.shader_dir, cache=self.cache),
                                  HUGE_MAP_SAMPLES, 2)
        return env_checks.texel_chi2(samples, table, weights, LEVELS["env"].alpha,
                                     block=HUGE_MAP_BLOCK)
