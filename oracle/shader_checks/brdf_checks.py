"""Pointwise and integral checks of the BRDF kernels (beyond the chi-square grid).

- pointwise: for every sampled direction, pdf(returned wi) equals the returned pdf and the
  returned weight equals f cos / pdf (f and pdf freshly evaluated), over the grid's materials
  and incidences and over random ones;
- normalisation: the lobe pdf's quadrature over the sphere plus the sampler's rejected fraction
  is 1;
- albedo: the directional albedo (quadrature of f cos) is at most 1 for glTF inputs, and the
  sampler's Monte Carlo estimate (mean weight) agrees with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from oracle.shader_checks.chi2_grid import (
    COLOURS,
    ROUGHNESS,
    THETA_DEG,
    GridConfig,
    GridPoint,
    PointResult,
    bins_for,
    lobe_integrals,
)
from oracle.stats.checks import CheckResult
from oracle.stats.corrections import sidak_z
from oracle.stats.levels import LEVELS
from vulkan_pt.harness.kernels import BrdfKernels, BrdfMaterial

# float32 evaluation of the same expressions at the same inputs: a few ulps (the kernel and
# the sampler are separate compilations, so contraction into FMAs may differ).
PDF_RTOL = 1e-5
WEIGHT_RTOL = 1e-4
# Quadrature accuracy of the pdf integral (see chi2_grid.INTEGRAL_TOLERANCE) and of f cos.
NORMALISATION_ATOL = 3e-4
ALBEDO_RTOL = 3e-4
ALBEDO_BOUND = 1.0 + 1e-3
ALBEDO_MATERIALS = ((0.0, "white"), (0.0, "orange"), (0.0, "black"), (1.0, "white"),
                    (1.0, "orange"))


@dataclass
class PointwiseCase:
    material: BrdfMaterial
    wo: np.ndarray  # (n, 3) or (3,)
    label: str


def pointwise_cases(n_random: int = 200_000, seed: int = 7) -> list[PointwiseCase]:
    """The grid's materials x incidences, and random materials / incidences."""
    cases = []
    for r in ROUGHNESS:
        for t in THETA_DEG:
            for m, c in ((0.0, "white"), (0.0, "black"), (0.0, "hot"), (1.0, "orange")):
                p = GridPoint("combined", t, r, m, c)
                cases.append(PointwiseCase(p.material(), p.wo(), p.key))
    rng = np.random.default_rng(seed)
    cos = rng.uniform(1e-3, 1.0, n_random)
    phi = rng.uniform(0, 2 * np.pi, n_random)
    sin = np.sqrt(1 - cos**2)
    wo = np.stack([sin * np.cos(phi), sin * np.sin(phi), cos], axis=1).astype(np.float32)
    mat = BrdfMaterial(rng.random((n_random, 3)), (rng.random(n_random) < 0.5).astype(float),
                       10.0 ** rng.uniform(-3, 0, n_random))
    cases.append(PointwiseCase(mat, wo, "random"))
    return cases


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return np.abs(a - b) / np.maximum(np.abs(b), 1e-30)


def pointwise(kernels: BrdfKernels, cases: list[PointwiseCase], samples: int = 20_000,
              seed: int = 11) -> tuple[CheckResult, CheckResult]:
    """(pdf check, weight check) over all cases (one batch each)."""
    rng = np.random.default_rng(seed)
    worst_pdf, worst_w = (0.0, "every sample (exact)"), (0.0, "every sample (exact)")
    bad_pdf = bad_w = 0
    total = 0
    for case in cases:
        n = samples if np.ndim(case.wo) == 1 else len(case.wo)
        u = rng.random((n, 3), dtype=np.float32)
        s = kernels.sample(case.material, case.wo, u[:, 0], u[:, 1:])
        e = kernels.eval(_take(case.material, s.valid), _rows(case.wo, s.valid), s.wi[s.valid])
        v = s.valid
        total += int(v.sum())
        # A valid sample has a positive, finite pdf; its weight is finite and non-negative.
        finite = np.isfinite(s.pdf[v]) & (s.pdf[v] > 0) & np.all(np.isfinite(s.weight[v]), 1)
        bad_pdf += int((~finite).sum())
        r_pdf = _rel(s.pdf[v], e.pdf)
        expect_w = (e.f.astype(np.float64) * s.wi[v, 2:3]
                    / np.maximum(e.pdf[:, None].astype(np.float64), 1e-30))
        r_w = (np.abs(s.weight[v].astype(np.float64) - expect_w).max(axis=1)
               / np.maximum(np.abs(expect_w).max(axis=1), 1e-30))
        # Rejected samples carry no weight.
        bad_w += int(np.any(s.weight[~v] != 0, axis=1).sum())
        if r_pdf.size and r_pdf.max() > worst_pdf[0]:
            worst_pdf = (float(r_pdf.max()), case.label)
        if r_w.size and r_w.max() > worst_w[0]:
            worst_w = (float(r_w.max()), case.label)
    pdf_ok = worst_pdf[0] <= PDF_RTOL and bad_pdf == 0
    w_ok = worst_w[0] <= WEIGHT_RTOL and bad_w == 0
    return (
        CheckResult("pointwise_pdf", pdf_ok,
                    f"worst |pdf(wi) - returned pdf| / pdf = {worst_pdf[0]:.2e} at {worst_pdf[1]} "
                    f"(bound {PDF_RTOL:g}); {bad_pdf} valid samples with pdf <= 0 or non-finite; "
                    f"{total} samples", worst_pdf[0]),
        CheckResult("pointwise_weight", w_ok,
                    f"worst |weight - f cos / pdf| / |f cos / pdf| = {worst_w[0]:.2e} at "
                    f"{worst_w[1]} (bound {WEIGHT_RTOL:g}); {bad_w} rejected samples with "
                    f"non-zero weight", worst_w[0]),
    )


def _take(m: BrdfMaterial, sel: np.ndarray) -> BrdfMaterial:
    def pick(x, trailing: int):
        x = np.asarray(x)
        return x[sel] if x.ndim > trailing else x

    return BrdfMaterial(pick(m.base_color, 1), pick(m.metallic, 0), pick(m.roughness, 0))


def _rows(wo: np.ndarray, sel: np.ndarray) -> np.ndarray:
    return wo[sel] if np.ndim(wo) == 2 else wo


def normalisation(results: list[PointResult], samples: int, lobe: str) -> CheckResult:
    """|integral of the pdf + rejected fraction - 1| within quadrature tolerance plus 5 binomial
    standard errors of the rejected fraction."""
    worst, where, fails = 0.0, "", []
    for r in results:
        if r.point.lobe != lobe:
            continue
        p = r.rejected
        tol = NORMALISATION_ATOL + 5.0 * np.sqrt(max(p * (1 - p), 1.0 / samples) / samples)
        dev = abs(r.integral + r.rejected - 1.0)
        if not np.isfinite(dev) or dev > tol:
            fails.append(r.point.key)
        if not np.isfinite(dev) or dev / tol > worst:
            worst, where = (float(dev / tol) if np.isfinite(dev) else np.inf), r.point.key
    return CheckResult(f"normalisation_{lobe}", not fails,
                       f"worst |integral + rejected - 1| / tolerance = {worst:.3f} at {where}; "
                       f"failing: {fails[:5]}", worst, {"failing": fails})


def albedo_quadrature(kernels: BrdfKernels, point: GridPoint, config: GridConfig) -> np.ndarray:
    """The directional albedo (rgb) by quadrature of f cos over the sphere."""
    _, total = lobe_integrals(kernels, point, bins_for(point, config), config.order)
    return total[1:4]


def albedo_points() -> list[GridPoint]:
    return [GridPoint("combined", t, r, m, c) for r in ROUGHNESS for t in THETA_DEG
            for m, c in ALBEDO_MATERIALS]


def albedo_bound(albedos: dict[GridPoint, np.ndarray]) -> CheckResult:
    """Energy. With c_diff = 0 (metals, black dielectrics) f is the GGX microfacet lobe alone,
    whose albedo is at most max F <= 1. With c_diff > 0 the contract's BRDF (glTF's compact
    Appendix B form) is not energy conserving: the diffuse lobe is weighted by 1 - F(v.h), small
    for most l even where the specular lobe reflects F(v.h) ~ 1 at grazing incidence (white
    dielectrics reach 1.89 at 89.5 deg); there only the per-lobe bound holds, albedo <=
    1 + max(c_diff) (specular part <= 1, diffuse part <= max(c_diff))."""
    worst, where, fails = 0.0, "", []
    for p, a in albedos.items():
        c = np.asarray(COLOURS[p.colour]) * (1.0 - (p.metallic or 0.0))
        bound = ALBEDO_BOUND + float(c.max())
        score = float(np.max(a)) / bound
        if score > 1.0:
            fails.append(p.key)
        if score > worst:
            worst, where = score, f"{p.key} (albedo {np.max(a):.4f}, bound {bound:.4f})"
    return CheckResult("albedo_bound", not fails,
                       f"largest albedo / bound = {worst:.4f} at {where}; failing: {fails[:5]}",
                       worst, {"failing": fails})


def albedo_mc(results: list[PointResult], alpha: float = LEVELS["brdf_albedo"].alpha,
              n_tests: int | None = None) -> CheckResult:
    """The sampler's mean weight against the quadrature albedo, per channel: z-test at a
    Šidák-corrected level (over ``n_tests`` points x 3 channels; default: the points given)
    plus the quadrature tolerance."""
    pts = [r for r in results if r.point.lobe == "combined" and r.albedo_mc is not None]
    z = sidak_z(alpha, 3 * max(1, n_tests or len(pts)))
    worst, where, fails = 0.0, "", []
    for r in pts:
        a, m, se = np.array(r.albedo), np.array(r.albedo_mc), np.array(r.albedo_mc_se)
        tol = z * se + ALBEDO_RTOL * np.abs(a) + 1e-7
        score = float(np.max(np.abs(m - a) / tol))
        if score > 1.0:
            fails.append(r.point.key)
        if score > worst:
            worst, where = score, r.point.key
    return CheckResult("albedo_mc", not fails,
                       f"worst |mean weight - quadrature albedo| / tolerance = {worst:.3f} at "
                       f"{where} (z = {z:.2f}); failing: {fails[:5]}", worst,
                       {"failing": fails})
