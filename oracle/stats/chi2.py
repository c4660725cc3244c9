"""Pearson's chi-square goodness of fit, to the standard of ``mitsuba.chi2.ChiSquareTest``.

As Mitsuba: cells are sorted by expected count and those below ``POOL_THRESHOLD`` are pooled in
that order until each pool reaches it; the p-value is the upper tail of chi^2(dof) with dof =
cells after pooling - 1 (the sample count is fixed, nothing else is fitted). Unlike Mitsuba the
last, under-full pool is merged into the previous group rather than dropped, and callers pass
an explicit cell for samples the sampler rejected, so that a pdf whose mass is wrong fails even
when its shape is right. Significance levels carry a Šidák correction over the whole family.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

POOL_THRESHOLD = 5.0


@dataclass
class Chi2Result:
    statistic: float
    dof: int
    p_value: float
    pooled_in: int  # cells below the threshold
    pooled_out: int  # pools they formed
    zero_expected_hits: int  # samples in cells whose expected count is exactly 0

    def passed(self, level: float) -> bool:
        return self.dof >= 1 and np.isfinite(self.p_value) and self.p_value >= level


def pearson(observed: np.ndarray, expected: np.ndarray,
            threshold: float = POOL_THRESHOLD) -> Chi2Result:
    obs = np.asarray(observed, dtype=np.float64).reshape(-1)
    exp = np.asarray(expected, dtype=np.float64).reshape(-1)
    if obs.shape != exp.shape:
        raise ValueError("observed and expected differ in shape")
    if np.any(exp < 0) or not np.all(np.isfinite(exp)):
        raise ValueError("expected counts must be finite and non-negative")
    zero_hits = int(obs[exp == 0].sum())
    order = np.argsort(exp, kind="stable")
    obs, exp = obs[order], exp[order]
    high = exp >= threshold
    groups_o = list(obs[high])
    groups_e = list(exp[high])
    low_o, low_e = obs[~high], exp[~high]
    keep = (low_o != 0) | (low_e != 0)
    low_o, low_e = low_o[keep], low_e[keep]
    pooled_o, pooled_e = [], []
    acc_o = acc_e = 0.0
    for o, e in zip(low_o, low_e, strict=True):
        acc_o += o
        acc_e += e
        if acc_e >= threshold:
            pooled_o.append(acc_o)
            pooled_e.append(acc_e)
            acc_o = acc_e = 0.0
    if acc_o or acc_e:  # the under-full remainder joins the last pool (or the smallest cell)
        if pooled_e:
            pooled_o[-1] += acc_o
            pooled_e[-1] += acc_e
        elif groups_e:
            groups_o[0] += acc_o
            groups_e[0] += acc_e
        else:
            pooled_o.append(acc_o)
            pooled_e.append(acc_e)
    o = np.array(groups_o + pooled_o)
    e = np.array(groups_e + pooled_e)
    dof = len(e) - 1
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(e > 0, (o - e) ** 2 / np.where(e > 0, e, 1.0), np.where(o > 0, np.inf, 0))
    stat = float(terms.sum())
    p = float(stats.chi2.sf(stat, dof)) if dof >= 1 else float("nan")
    return Chi2Result(stat, dof, p, int((~high).sum()), len(pooled_e), zero_hits)


def dump_tables(path: Path, observed: np.ndarray, expected: np.ndarray, header: str,
                extra: dict[str, float] | None = None) -> Path:
    """Observed / expected / difference tables as text (and .npz beside it) for a failure."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    obs = np.atleast_2d(np.asarray(observed, dtype=np.float64))
    exp = np.atleast_2d(np.asarray(expected, dtype=np.float64))
    np.savez_compressed(path.with_suffix(".npz"), observed=obs, expected=exp,
                        **{k: np.float64(v) for k, v in (extra or {}).items()})
    with np.printoptions(linewidth=200, threshold=10**7, precision=1, suppress=True):
        lines = [header]
        for k, v in (extra or {}).items():
            lines.append(f"{k} = {v}")
        for name, table in (("observed", obs), ("expected", exp), ("observed - expected",
                                                                   obs - exp)):
            lines += ["", f"== {name} ({table.shape[0]} x {table.shape[1]})", str(table)]
    path.write_text("\n".join(lines) + "\n")
    return path
