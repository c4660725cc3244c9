"""Checks of environment importance sampling: the host alias table and include/env.glsl.

- implied pmf: bucket i is drawn with probability p_i = (q_i + sum over j aliasing to i of
  (1 - q_j)) / N; this must equal the target w_i / sum w up to float32 rounding of q (and of
  the 24-bit coin it is compared with): |p_i - target_i| <= (1 + k_i) 2^-23 / N, k_i the
  number of buckets aliasing to i. Zero-weight texels must be unreachable (p_i = 0 exactly).
- texel chi-square: the GLSL sampler's texel indices against the target pmf;
- direction chi-square: sampled directions mapped back to (u, v) with the documented inverse
  (docs/conventions.md, independent numpy), binned on texel-aligned cells, against env_pdf
  integrated with the lat-long Jacobian dω = 2 pi^2 sin(pi v) du dv (so a pdf missing its
  1 / sin(theta) fails); the same quadrature gives the pdf's integral over the sphere (= 1);
- pointwise: env_pdf(returned direction) equals the returned pdf.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from oracle.stats.checks import CheckResult
from oracle.stats.chi2 import pearson
from scenes.model import EnvMap
from vpt_common.latlong import direction_to_uv, uv_to_direction
from vulkan_pt.gpu_scene import env_sampling_weights
from vulkan_pt.harness.kernels import EnvKernels, EnvTable

PDF_INTEGRAL_ATOL = 1e-5  # texel-aligned Gauss-Legendre of a piecewise-constant integrand
POINTWISE_RTOL = 1e-5
POINTWISE_MISMATCH = 1e-4  # samples whose texel rounds to a neighbour at a texel edge
# env_direction_to_uv takes v from acos(d.y), which lavapipe evaluates to 1.6e-4 rad (GLSL
# allows that), and env_pdf takes sin(theta) from sqrt(1 - d.y^2), which cancels near the
# poles: directions closer than this to a texel row edge, or with sin(theta) below
# POLE_SIN_MIN, may be looked up in the neighbouring row or with a wrong sin(theta). The
# checks that compare env_pdf with env_sample's pdf leave them out (well_conditioned);
# test_env_lookup_precision holds the lookup to the strict standard, every direction included
# (docs/design.md, Precision on lavapipe).
ROW_EDGE_MARGIN = 3e-4
POLE_SIN_MIN = 0.2


def target_pmf(weights: np.ndarray) -> np.ndarray:
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    return w / w.sum()


def implied_pmf(q: np.ndarray, alias: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    n = len(q)
    return (q + np.bincount(np.asarray(alias, dtype=np.int64), weights=1.0 - q,
                            minlength=n)) / n


def check_implied_pmf(table: EnvTable, weights: np.ndarray) -> CheckResult:
    n = len(table.q)
    target = target_pmf(weights)
    p = implied_pmf(table.q, table.alias)
    donors = np.bincount(table.alias.astype(np.int64), weights=(table.q < 1.0).astype(float),
                         minlength=n)
    bound = (1.0 + donors) * 2.0**-23 / n
    err = np.abs(p - target)
    zero_reachable = int(np.count_nonzero(p[target == 0] != 0))
    stored = np.abs(table.pmf.astype(np.float64) - target)
    stored_ok = bool(np.all(stored <= 2.0**-24 * target + 1e-45))
    i = int(np.argmax(err / bound))
    ok = bool(np.all(err <= bound)) and zero_reachable == 0 and stored_ok
    return CheckResult(
        "alias_pmf", ok,
        f"worst |implied - target| = {err[i]:.3g} at texel {i} (bound {bound[i]:.3g}, "
        f"{err[i] / bound[i]:.3f} of it); {zero_reachable} zero-weight texels reachable; stored "
        f"pmf within float32 rounding: {stored_ok}", float(err[i] / bound[i]))


@dataclass
class EnvSamples:
    dirs: np.ndarray
    pdf: np.ndarray
    texel: np.ndarray


def draw(kernels: EnvKernels, n: int, seed: int) -> EnvSamples:
    rng = np.random.default_rng(seed)
    r = rng.integers(0, 2**32, n, dtype=np.uint32)
    u = rng.random((n, 3), dtype=np.float32)  # multiples of 2^-24, as rand_pt
    s = kernels.sample(r, u[:, 0], u[:, 1], u[:, 2])
    return EnvSamples(s.dir, s.pdf, s.texel)


def texel_chi2(samples: EnvSamples, table: EnvTable, weights: np.ndarray, level: float,
               block: tuple[int, int] = (1, 1)) -> CheckResult:
    """Texel indices against the target pmf, optionally over blocks of (rows, columns)."""
    target = target_pmf(weights)
    n = len(samples.texel)
    h, w = table.height, table.width
    by, bx = block
    obs = np.bincount(samples.texel.astype(np.int64), minlength=h * w).astype(np.float64)
    if obs.size != h * w:
        return CheckResult("env_chi2_texel", False, f"texel index out of range ({obs.size})")

    def blocks(a: np.ndarray) -> np.ndarray:
        return a.reshape(h // by, by, w // bx, bx).sum(axis=(1, 3)).reshape(-1)

    obs_b, exp_b = blocks(obs), blocks(n * target)
    if np.count_nonzero(exp_b) == 1:  # one reachable cell: every sample must be in it
        only = int(np.flatnonzero(exp_b)[0])
        ok = obs_b[only] == n
        return CheckResult("env_chi2_texel", bool(ok),
                           f"single reachable texel: {int(obs_b[only])} of {n} samples in it",
                           float(n - obs_b[only]))
    res = pearson(obs_b, exp_b)
    ok = res.passed(level) and res.zero_expected_hits == 0
    return CheckResult("env_chi2_texel", ok,
                       f"statistic {res.statistic:.1f}, dof {res.dof}, p {res.p_value:.3g} "
                       f"(level {level:.3g}); {res.zero_expected_hits} samples in zero-weight "
                       f"cells", res.p_value)


@dataclass
class DirectionResult:
    chi2: CheckResult
    integral: CheckResult


def direction_chi2(kernels: EnvKernels, samples: EnvSamples, level: float, sub: int = 4,
                   order: int = 3) -> DirectionResult:
    """Sampled directions on (W sub) x (H sub) texel-aligned (u, v) cells against env_pdf."""
    t = kernels.table
    nu, nv = t.width * sub, t.height * sub
    n = len(samples.pdf)
    ok_s = samples.pdf > 0
    u, v = direction_to_uv(samples.dirs[ok_s], t.rotation_deg)
    iu = np.clip((u * nu).astype(np.int64), 0, nu - 1)
    iv = np.clip((v * nv).astype(np.int64), 0, nv - 1)
    obs = np.bincount(iv * nu + iu, minlength=nu * nv).astype(np.float64)
    # Gauss-Legendre nodes in every cell; the pdf comes from the GLSL env_pdf.
    x, w = np.polynomial.legendre.leggauss(order)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    cu = (np.arange(nu)[:, None] + x[None, :]).reshape(-1) / nu  # (nu * order,)
    cv = (np.arange(nv)[:, None] + x[None, :]).reshape(-1) / nv
    U, V = np.meshgrid(cu, cv)  # (nv * order, nu * order)
    pdf = kernels.pdf(uv_to_direction(U.reshape(-1), V.reshape(-1), t.rotation_deg)
                      .astype(np.float32)).astype(np.float64).reshape(U.shape)
    jac = 2 * np.pi**2 * np.sin(np.pi * V)
    wts = np.outer(np.tile(w, nv), np.tile(w, nu)) / (nu * nv)
    cell = (pdf * jac * wts).reshape(nv, order, nu, order).sum(axis=(1, 3)).reshape(-1)
    integral = float(cell.sum())
    observed = np.append(obs, float((~ok_s).sum()))
    expected = np.append(n * cell, n * max(0.0, 1.0 - integral))
    res = pearson(observed, expected)
    chi_ok = res.passed(level) and integral <= 1.0 + 1e-3
    return DirectionResult(
        CheckResult("env_chi2_direction", chi_ok,
                    f"statistic {res.statistic:.1f}, dof {res.dof}, p {res.p_value:.3g} (level "
                    f"{level:.3g}); {int((~ok_s).sum())} samples with pdf 0", res.p_value),
        CheckResult("env_pdf_normalisation", abs(integral - 1.0) <= PDF_INTEGRAL_ATOL,
                    f"integral of env_pdf over the sphere = {integral:.8f} (tolerance "
                    f"{PDF_INTEGRAL_ATOL:g})", abs(integral - 1.0)),
    )


def well_conditioned(dirs: np.ndarray, table: EnvTable) -> np.ndarray:
    """Directions away from texel row edges (by ROW_EDGE_MARGIN in theta) and the poles."""
    _, v = direction_to_uv(dirs, table.rotation_deg)
    theta = np.pi * v
    row = theta * table.height / np.pi
    edge = np.abs(row - np.round(row)) * np.pi / table.height
    return (edge >= ROW_EDGE_MARGIN) & (np.sin(theta) >= POLE_SIN_MIN)


def pointwise(kernels: EnvKernels, samples: EnvSamples, strict: bool = False) -> CheckResult:
    """env_pdf(returned direction) against the returned pdf; unless ``strict``, over the
    well-conditioned directions only."""
    ok_s = samples.pdf > 0
    if not strict:
        ok_s &= well_conditioned(samples.dirs, kernels.table)
    fresh = kernels.pdf(samples.dirs[ok_s]).astype(np.float64)
    ret = samples.pdf[ok_s].astype(np.float64)
    rel = np.abs(fresh - ret) / ret
    mismatch = float(np.mean(rel > POINTWISE_RTOL)) if rel.size else 0.0
    worst_typical = float(np.quantile(rel, 1.0 - POINTWISE_MISMATCH)) if rel.size else 0.0
    ok = mismatch <= POINTWISE_MISMATCH
    return CheckResult("env_lookup_precision" if strict else "env_pointwise", ok,
                       f"{mismatch:.2e} of samples have |env_pdf(dir) - returned pdf| / pdf > "
                       f"{POINTWISE_RTOL:g} (allowed {POINTWISE_MISMATCH:g}: texel-edge rounding);"
                       f" the {1 - POINTWISE_MISMATCH:.4f} quantile of the error is "
                       f"{worst_typical:.2e}; {int(ok_s.sum())} samples", mismatch)


def sampling_maps() -> dict[str, tuple[np.ndarray, float, float, int]]:
    """The maps the sampling checks run on (the shader tests and `vpt checks`): name ->
    (pixels, rotation_deg, scale, direction-histogram cells per texel side)."""
    rng = np.random.default_rng(3)
    one_hot = np.zeros((16, 32, 3), np.float32)
    one_hot[5, 20] = 10.0
    pole = np.full((16, 32, 3), 0.01, np.float32)
    pole[0, 3] = 1000.0  # the row touching +Y: the largest 1/sin(theta) of any texel
    return {
        "constant": (np.ones((8, 16, 3), np.float32), 0.0, 1.0, 4),
        "one_hot": (one_hot, 0.0, 1.0, 2),
        "3x2": (rng.lognormal(0, 1, (2, 3, 3)).astype(np.float32), 0.0, 1.0, 8),
        "pole_hot": (pole, 0.0, 1.0, 2),
        "random_rotated": (rng.lognormal(0, 1.5, (32, 64, 3)).astype(np.float32), 37.0, 1.7, 1),
    }


def texel_weights(pixels: np.ndarray) -> np.ndarray:
    """The target weight of each texel (the renderer's own: luminance x solid angle)."""
    return env_sampling_weights(EnvMap(pixels)).reshape(pixels.shape[:2])
