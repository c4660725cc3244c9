"""Statistical checks of replicate-based estimates against an expectation or another estimate.

Two levels, both must pass:
- per pixel (and channel): t = diff / sqrt(variance of the diff); with K replicates per side the
  variance is itself estimated, so t follows Student's t with K - 1 degrees of freedom (the
  smaller K of the two sides, a conservative choice); the threshold is Sidak-corrected for the
  number of values tested, at family-wise level ``alpha``;
- aggregate: the mean difference over all tested values against its standard error (pixels
  are independent), normal, level ``alpha``: it catches a small coherent bias that no single
  pixel shows.
Values whose variance is ~0 on both sides (e.g. directly seen uniform env) must agree to
``exact_tol``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from oracle.stats.corrections import sidak

VAR_FLOOR = 1e-20
# Replicate spreads below float32 rounding of the mean are no noise to test against: such values
# (a directly seen constant env, summed in different orders by two renderers) must agree
# exactly, to a relative tolerance, instead of producing a huge t from a rounding-size variance.
REL_NOISE_FLOOR = 1e-5


@dataclass
class Verdict:
    passed: bool
    max_abs_t: float
    t_threshold: float
    aggregate_z: float
    z_threshold: float
    worst_exact: float
    count: int

    def __str__(self) -> str:
        return (
            f"{'PASS' if self.passed else 'FAIL'}: max|t| {self.max_abs_t:.2f} (<= "
            f"{self.t_threshold:.2f}), aggregate z {self.aggregate_z:.2f} (|z| <= "
            f"{self.z_threshold:.2f}), worst exact diff {self.worst_exact:.3g}, n={self.count}"
        )


def compare(
    mean_a: np.ndarray,
    var_a: np.ndarray,
    k_a: int,
    mean_b: np.ndarray,
    var_b: np.ndarray | None = None,
    k_b: int | None = None,
    mask: np.ndarray | None = None,
    alpha: float = 1e-3,
    exact_tol: float = 1e-5,
) -> Verdict:
    """Compare estimate a (mean, variance of the mean, K) with b: an exact expectation when
    ``var_b`` is None, another estimate otherwise."""
    a = np.asarray(mean_a, dtype=np.float64)
    b = np.broadcast_to(np.asarray(mean_b, dtype=np.float64), a.shape)
    var = np.asarray(var_a, dtype=np.float64)
    dof = k_a - 1
    if var_b is not None:
        var = var + np.asarray(var_b, dtype=np.float64)
        dof = min(k_a, k_b if k_b is not None else k_a) - 1
    sel = np.ones(a.shape, dtype=bool)
    if mask is not None:
        m = np.asarray(mask, dtype=bool)
        sel = np.broadcast_to(m[..., None] if m.ndim == a.ndim - 1 else m, a.shape)
    if not np.all(np.isfinite(a[sel])) or not np.all(np.isfinite(b[sel])):
        return Verdict(False, math.inf, 0.0, math.inf, 0.0, math.inf, int(sel.sum()))
    diff_all = a - b
    scale = np.maximum(np.abs(a), np.abs(b))
    noisy_all = sel & (var > VAR_FLOOR + (REL_NOISE_FLOOR * scale) ** 2)
    n = int(noisy_all.sum())
    t = np.abs(diff_all[noisy_all]) / np.sqrt(var[noisy_all])
    per_value = sidak(alpha, n)
    t_thr = float(stats.t.ppf(1.0 - per_value / 2.0, dof))
    # Channels of one pixel share paths (correlated): one aggregate per channel, Sidak over them.
    channels = a.shape[-1] if a.ndim == 3 else 1
    per_channel = sidak(alpha, channels)
    z_thr = float(stats.norm.ppf(1.0 - per_channel / 2.0))
    agg_z = 0.0
    for c in range(channels):
        pick = noisy_all[..., c] if a.ndim == 3 else noisy_all
        d = diff_all[..., c][pick] if a.ndim == 3 else diff_all[pick]
        v = var[..., c][pick] if a.ndim == 3 else var[pick]
        if d.size:
            z = float(d.sum() / math.sqrt(v.sum()))
            agg_z = z if abs(z) > abs(agg_z) else agg_z
    exact = sel & ~noisy_all
    rel = np.abs(diff_all[exact]) / np.maximum(1.0, scale[exact])
    worst_exact = float(rel.max()) if exact.any() else 0.0
    max_t = float(t.max()) if n else 0.0
    passed = max_t <= t_thr and abs(agg_z) <= z_thr and worst_exact <= exact_tol
    return Verdict(passed, max_t, t_thr, agg_z, z_thr, worst_exact, int(sel.sum()))
