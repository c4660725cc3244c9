"""Error of replicate images against a high-sample reference, in linear radiance: MSE, relMSE,
their replicate error bars, the bias floor, efficiency and fitted log-log slopes.

Definitions (per pixel p and channel, over K replicates X_k of one setting, reference mean R
with variance of the mean V_R, replicate sample variance s^2 with ddof 1):
- MSE = mean over k of mean_p (X_k - R)^2, minus mean_p V_R (the reference's own noise, known
  from its replicates, is not the renderer's error); error bar: std over k / sqrt(K).
- relMSE: the same with each pixel weighted by 1 / (R^2 + REL_EPS).
- bias floor (bias^2): d_p = (mean_k X_k - R)^2 - s^2 / K - V_R has expectation bias_p^2, so
  mean_p d_p estimates the squared bias whatever the variance. Its 95 % interval comes from the
  replicates, the unit of independence: the delete-one jackknife over the K replicates, with
  Student's t on K - 1 degrees of freedom. (An interval that treated the pixels as independent
  under-covered on heavy-tailed scenes — a sun, a small light — where one replicate's fireflies
  move many pixels together; tests/oracle/verdicts/convergence/test_error_curves.py measures the
  coverage of
  both.) The reference's own noise enters every jackknife estimate alike, so the interval leaves
  it out: with the reference at 32x the top level's samples it is a small part. An unbiased
  renderer's floor is 0 within the interval, a biased one's a positive constant that its MSE
  flattens at.
- efficiency = 1 / (relative variance x seconds), the relative variance mean_p s^2 / (R^2 + eps).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy import stats

REL_EPS = 1e-2  # relMSE's denominator guard (as in the denoising literature)
Z95 = 1.959963984540054
LUMINANCE = np.array([0.212671, 0.715160, 0.072169])


@dataclass
class CurvePoint:
    spp: int
    seconds: float  # median over replicates of the sampling wall clock (+ denoise, if any)
    mse: float
    mse_se: float
    rmse: float
    relmse: float
    relmse_se: float
    variance: float  # mean per-pixel replicate variance of one image
    rel_variance: float
    bias2: float  # bias floor, absolute
    bias2_ci: tuple[float, float]
    rel_bias2: float  # bias floor, relative (the relMSE's weights)
    rel_bias2_ci: tuple[float, float]
    efficiency: float  # 1 / (rel_variance x seconds)
    replicates: int

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["bias2_ci"], d["rel_bias2_ci"] = list(self.bias2_ci), list(self.rel_bias2_ci)
        return {k: _finite_or_none(v) for k, v in d.items()}


def _finite_or_none(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, list):
        return [_finite_or_none(x) for x in v]
    return v


def floor_terms(x: np.ndarray, r: np.ndarray, vr: np.ndarray) -> np.ndarray:
    """Per pixel and channel, d = (mean_k X_k - R)^2 - s^2 / K - V_R (see the module)."""
    k = x.shape[0]
    return (x.mean(axis=0) - r) ** 2 - x.var(axis=0, ddof=1) / k - vr


def jackknife_floor(x: np.ndarray, r: np.ndarray, vr: np.ndarray,
                    w: np.ndarray | float = 1.0) -> tuple[float, tuple[float, float]]:
    """The (weighted) bias floor mean_p w d_p and its 95 % delete-one jackknife interval over
    the K replicates (Student's t, K - 1 degrees of freedom)."""
    k = x.shape[0]
    full = float(np.nanmean(floor_terms(x, r, vr) * w))
    if k < 3:
        return full, (float("-inf"), float("inf"))
    leave_out = np.array([np.nanmean(floor_terms(np.delete(x, i, axis=0), r, vr) * w)
                          for i in range(k)])
    se = math.sqrt((k - 1) / k * float(((leave_out - leave_out.mean()) ** 2).sum()))
    half = float(stats.t.ppf(0.975, k - 1)) * se
    return full, (full - half, full + half)


def curve_point(images: np.ndarray, seconds: list[float], ref_mean: np.ndarray,
                ref_var: np.ndarray, spp: int) -> CurvePoint:
    """``images`` (K, H, W, 3) replicates of one setting; ``seconds`` per replicate."""
    x = np.asarray(images, dtype=np.float64)
    k = x.shape[0]
    r = np.asarray(ref_mean, dtype=np.float64)
    vr = np.asarray(ref_var, dtype=np.float64)
    w = 1.0 / (r * r + REL_EPS)
    sq = (x - r) ** 2
    per_rep = sq.mean(axis=(1, 2, 3)) - vr.mean()
    per_rep_rel = (sq * w).mean(axis=(1, 2, 3)) - (vr * w).mean()
    s2 = x.var(axis=0, ddof=1)
    bias2, bias2_ci = jackknife_floor(x, r, vr)
    rel_bias2, rel_bias2_ci = jackknife_floor(x, r, vr, w)
    t = float(np.median(seconds))
    rel_var = float((s2 * w).mean())
    mse = float(per_rep.mean())
    return CurvePoint(
        spp=spp, seconds=t, mse=mse, mse_se=float(per_rep.std(ddof=1) / math.sqrt(k)),
        rmse=math.sqrt(mse) if mse > 0 else float("nan"),
        relmse=float(per_rep_rel.mean()),
        relmse_se=float(per_rep_rel.std(ddof=1) / math.sqrt(k)),
        variance=float(s2.mean()), rel_variance=rel_var,
        bias2=bias2, bias2_ci=bias2_ci, rel_bias2=rel_bias2, rel_bias2_ci=rel_bias2_ci,
        efficiency=1.0 / (rel_var * t) if rel_var > 0 and t > 0 else float("inf"),
        replicates=k,
    )


@dataclass
class SlopeFit:
    """log10(y) = intercept + slope log10(x), ordinary least squares over the points with
    y > 0, 95 % interval from Student's t with n - 2 degrees of freedom."""

    slope: float
    slope_ci: tuple[float, float]
    intercept: float
    points: int

    def to_json(self) -> dict[str, Any]:
        return _finite_or_none({"slope": self.slope, "slope_ci": list(self.slope_ci),
                                "intercept": self.intercept, "points": self.points})


def fit_slope(x: list[float], y: list[float]) -> SlopeFit | None:
    xs = np.asarray(x, dtype=np.float64)
    ys = np.asarray(y, dtype=np.float64)
    ok = (xs > 0) & (ys > 0) & np.isfinite(ys)
    if ok.sum() < 3:
        return None
    lx, ly = np.log10(xs[ok]), np.log10(ys[ok])
    res = stats.linregress(lx, ly)
    half = float(stats.t.ppf(0.975, ok.sum() - 2)) * float(res.stderr)
    return SlopeFit(float(res.slope), (float(res.slope) - half, float(res.slope) + half),
                    float(res.intercept), int(ok.sum()))


@dataclass
class ClampPoint:
    """The firefly clamp's effect at one threshold: relative bias of the image's mean
    luminance against the reference (95 % interval from both sides' replicates) and the floor."""

    threshold: float  # 0: clamp off
    rel_bias: float
    rel_bias_ci: tuple[float, float]
    point: CurvePoint

    def to_json(self) -> dict[str, Any]:
        return _finite_or_none({"threshold": self.threshold, "rel_bias": self.rel_bias,
                                "rel_bias_ci": list(self.rel_bias_ci),
                                "point": self.point.to_json()})


def clamp_point(threshold: float, images: np.ndarray, seconds: list[float],
                ref_mean: np.ndarray, ref_var: np.ndarray, spp: int) -> ClampPoint:
    x = np.asarray(images, dtype=np.float64)
    lum = (x @ LUMINANCE).mean(axis=(1, 2))  # (K,) each replicate's mean luminance
    ref_lum = float((np.asarray(ref_mean) @ LUMINANCE).mean())
    # the reference's pixels are independent: the variance of their mean luminance adds up
    n = ref_mean.shape[0] * ref_mean.shape[1]
    ref_lum_var = float((np.asarray(ref_var) @ (LUMINANCE ** 2)).sum()) / (n * n)
    diff = float(lum.mean()) - ref_lum
    half = Z95 * math.sqrt(float(lum.var(ddof=1)) / lum.size + ref_lum_var)
    scale = abs(ref_lum) if ref_lum != 0 else 1.0
    return ClampPoint(threshold, diff / scale, ((diff - half) / scale, (diff + half) / scale),
                      curve_point(x, seconds, ref_mean, ref_var, spp))
