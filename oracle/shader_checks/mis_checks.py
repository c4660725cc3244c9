"""MIS checks: the power heuristic itself, and the closest-hit / miss code that feeds it — the
include functions the stages call (env_nee, brdf_continuation, env_miss_radiance), run by
vulkan_pt/harness/glsl/shading_mis.comp.

- weights sum: power_heuristic(a, b) + power_heuristic(b, a) = 1 wherever a, b > 0, over pdfs
  from 1e-30 to 1e30; and at the env-NEE directions of random shading points, the weight the
  NEE applied plus the weight the miss radiance applies to a
  BRDF-sampled ray in the same direction (payload pdf = the combined brdf_pdf) is 1;
- NEE pdfs: the NEE's contribution equals f cos Le w / p_light with p_light =
  env_pdf(direction) and w = power_heuristic(p_light, brdf_pdf(direction)), freshly evaluated;
- continuation: the payload pdf the closest-hit hands to the next vertex is the combined
  brdf_pdf of the sampled direction, its weight is f cos / that pdf, and the miss shader along
  it applies power_heuristic(that pdf, env_pdf).
"""

from __future__ import annotations

import numpy as np

from oracle.shader_checks import env_checks
from oracle.stats.checks import CheckResult
from vulkan_pt.harness.kernels import (
    BrdfMaterial,
    EnvTable,
    MisKernels,
    ShadingInputs,
    ShadingMisKernels,
)

SUM_ATOL = 1e-6  # float32 1 / (1 + r^2) twice
RTOL = 1e-4  # the same float32 expressions, evaluated along two code paths


def power_heuristic_sum(k: MisKernels, n: int = 500_000, seed: int = 5) -> CheckResult:
    rng = np.random.default_rng(seed)
    a = 10.0 ** rng.uniform(-30, 30, n)
    b = np.concatenate([10.0 ** rng.uniform(-30, 30, n - 1000), a[: 1000]])  # some a == b
    wab, wba = k.power_heuristic(a, b)
    s = wab.astype(np.float64) + wba
    worst = float(np.nanmax(np.abs(s - 1.0))) if np.all(np.isfinite(s)) else np.inf
    in_range = bool(np.all((wab >= 0) & (wab <= 1) & (wba >= 0) & (wba <= 1)))
    w1, w0 = k.power_heuristic(np.array([1.0, 1e30, 1e-30]), np.zeros(3))
    ends = bool(np.all(w1 == 1.0) and np.all(w0 == 0.0))
    ok = worst <= SUM_ATOL and in_range and ends
    return CheckResult("mis_weights_sum", ok,
                       f"worst |w(a, b) + w(b, a) - 1| = {worst:.2e} for pdfs in [1e-30, 1e30] "
                       f"(bound {SUM_ATOL:g}); weights in [0, 1]: {in_range}; w(a, 0) = 1 and "
                       f"w(0, a) = 0: {ends}", worst)


def mis_env_table(seed: int = 21) -> EnvTable:
    """A rotated, scaled random map with a hot texel, so that MIS weights span (0, 1)."""
    rng = np.random.default_rng(seed)
    px = rng.lognormal(0.0, 1.0, (16, 32, 3)).astype(np.float32)
    px[5, 9] = 400.0
    return EnvTable.from_pixels(px, rotation_deg=37.0, scale=1.7)


def shading_inputs(n: int = 200_000, seed: int = 9) -> ShadingInputs:
    rng = np.random.default_rng(seed)

    def unit(x: np.ndarray) -> np.ndarray:
        return x / np.linalg.norm(x, axis=1, keepdims=True)

    ng = unit(rng.normal(size=(n, 3)))
    ns = unit(ng + 0.3 * rng.normal(size=(n, 3)))
    ns = np.where((ns * ng).sum(1, keepdims=True) > 0.05, ns, ng)
    v = unit(rng.normal(size=(n, 3)))
    v = np.where((v * ng).sum(1, keepdims=True) < 0, -v, v)  # the viewer is in front
    rough = np.where(rng.random(n) < 0.2, 1e-3, 10.0 ** rng.uniform(-2, 0, n))
    metal = np.where(rng.random(n) < 0.3, 1.0, np.where(rng.random(n) < 0.5, 0.0,
                                                         rng.random(n)))
    mat = BrdfMaterial(rng.random((n, 3)), metal, rough)
    return ShadingInputs(mat, ns, ng, v, rng.random((n, 4)), rng.random((n, 3)),
                         rng.integers(0, 2**32, n, dtype=np.uint32))


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    scale = np.maximum(np.abs(b).max(axis=-1) if b.ndim > 1 else np.abs(b), 1e-30)
    d = np.abs(a - b)
    return (d.max(axis=-1) if d.ndim > 1 else d) / scale


def well_conditioned(out: dict[str, np.ndarray], table: EnvTable) -> np.ndarray:
    """Env samples whose lookup env_pdf resolves (env_checks.well_conditioned); with
    ``strict`` tests, pass a mask of all True instead."""
    return env_checks.well_conditioned(out["light"][:, :3], table)


def _contributes(out: dict[str, np.ndarray]) -> np.ndarray:
    f, light_pdf = out["nee_fresh"][:, :3], out["light"][:, 3]
    return (light_pdf > 0) & (out["weights"][:, 3] > 0) & (f.max(axis=1) > 0)


def nee_pdfs(out: dict[str, np.ndarray], mask: np.ndarray) -> CheckResult:
    f, p_light = out["nee_fresh"][:, :3], out["nee_fresh"][:, 3]
    le, wi_z = out["nee_fresh2"][:, :3], out["nee_miss"][:, 3]
    w = out["weights"][:, 0]
    live = _contributes(out)
    with np.errstate(divide="ignore", invalid="ignore"):
        expect = np.where(live[:, None], f * wi_z[:, None] * le * (w / p_light)[:, None], 0.0)
    err = _rel(out["nee"][:, :3], expect)[mask]
    rays = out["nee"][:, 3][mask]
    rays_ok = bool(np.all(rays == live[mask]))
    worst = float(np.max(err)) if err.size else 0.0
    ok = worst <= RTOL and rays_ok and np.isfinite(worst)
    return CheckResult("mis_nee_pdfs", ok,
                       f"worst relative error of the NEE contribution against fresh pdfs "
                       f"{worst:.2e} (bound {RTOL:g}) over {int(mask.sum())} points "
                       f"({int(live[mask].sum())} contributing); one shadow ray exactly where "
                       f"it contributes: {rays_ok}", worst)


def weights_sum_at_light(out: dict[str, np.ndarray], mask: np.ndarray) -> CheckResult:
    f, le = out["nee_fresh"][:, :3], out["nee_fresh2"][:, :3]
    es_pdf, wi_z = out["light"][:, 3], out["nee_miss"][:, 3]
    bsdf_pdf = out["nee_fresh2"][:, 3]
    live = _contributes(out) & (bsdf_pdf > 0) & mask
    c = np.argmax(f * le, axis=1)  # the channel carrying most of the contribution
    rows = np.arange(len(c))
    with np.errstate(divide="ignore", invalid="ignore"):
        w_nee = out["nee"][rows, c] * es_pdf / (f[rows, c] * wi_z * le[rows, c])
        w_bsdf = out["nee_miss"][rows, c] / le[rows, c]
    s = (w_nee + w_bsdf)[live]
    worst = float(np.max(np.abs(s - 1.0))) if s.size else 0.0
    ok = bool(np.all(np.isfinite(s))) and worst <= RTOL
    return CheckResult("mis_weights_sum", ok,
                       f"worst |w_nee + w_bsdf - 1| at the env sample directions = {worst:.2e} "
                       f"(bound {RTOL:g}) over {int(live.sum())} directions", worst)


def continuation(out: dict[str, np.ndarray]) -> CheckResult:
    alive = out["cont_dir"][:, 3] == 0
    pdf, fresh = out["cont"][:, 3], out["cont_fresh"][:, 3]
    f, wc_z = out["cont_fresh"][:, :3], out["cont_fresh2"][:, 3]
    err_pdf = _rel(pdf[alive], fresh[alive])
    with np.errstate(divide="ignore", invalid="ignore"):
        expect_w = f[alive] * (wc_z[alive] / fresh[alive])[:, None]
        expect_miss = out["cont_fresh2"][alive, :3] * out["weights"][alive, 2:3]
    err_w = _rel(out["cont"][alive, :3], expect_w)
    err_miss = _rel(out["cont_miss"][alive, :3], expect_miss)
    err_dir = _rel(out["cont_dir"][alive, :3], out["cont_ref"][alive, :3])
    dead_clean = bool(np.all(out["cont_miss"][~alive, :3] == 0))
    valid_ok = bool(np.all(out["cont_ref"][alive, 3] == 1))
    worst = max(float(np.max(e)) if e.size else 0.0
                for e in (err_pdf, err_w, err_miss, err_dir))
    ok = np.isfinite(worst) and worst <= RTOL and dead_clean and valid_ok and alive.any()
    return CheckResult("mis_continuation", bool(ok),
                       f"worst relative errors over {int(alive.sum())} continued paths: payload "
                       f"pdf vs brdf_pdf {np.max(err_pdf):.2e}, payload weight vs f cos / pdf "
                       f"{np.max(err_w):.2e}, miss radiance vs Le w(pdf, env_pdf) "
                       f"{np.max(err_miss):.2e}, direction {np.max(err_dir):.2e} (bound "
                       f"{RTOL:g}); continued only where brdf_sample is valid: {valid_ok}",
                       worst)


def run_shading(k: ShadingMisKernels, n: int = 200_000) -> dict[str, np.ndarray]:
    return k.run(shading_inputs(n))
