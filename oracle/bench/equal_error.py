"""Equal-error time: the seconds a renderer needs to bring an image's relMSE against a
high-sample reference down to a stated target.

For an unbiased estimator the relMSE of an n-sample image is its relative variance, which falls
as 1 / time: t(target) = rel_variance(n) x seconds(n) / target = 1 / (efficiency x target),
with the relative variance measured over independent replicates at n samples
(oracle.verdicts.convergence.error_curves.curve_point, the same definitions `vpt converge` plots).
The
measured relMSE and the bias floor are reported beside it: a renderer whose floor is above the
target never gets there, whatever the time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from oracle.verdicts.convergence.error_curves import curve_point


@dataclass(frozen=True)
class EqualError:
    target_relmse: float
    spp: int
    seconds: float  # median sampling seconds of one replicate
    relmse: float  # measured against the reference (its own noise subtracted)
    rel_variance: float
    rel_bias2_ci: tuple[float, float]
    time_to_target_s: float
    replicates: int

    def to_json(self) -> dict[str, Any]:
        return {"target_relmse": self.target_relmse, "spp": self.spp, "seconds": self.seconds,
                "relmse": self.relmse, "rel_variance": self.rel_variance,
                "rel_bias2_ci": list(self.rel_bias2_ci),
                "time_to_target_s": self.time_to_target_s, "replicates": self.replicates}


def equal_error(images: np.ndarray, seconds: list[float], ref_mean: np.ndarray,
                ref_var: np.ndarray, spp: int, target_relmse: float) -> EqualError:
    """``images`` (K, H, W, 3) independent replicates of ``spp`` samples; ``seconds`` each."""
    p = curve_point(images, seconds, ref_mean, ref_var, spp)
    t = p.rel_variance * p.seconds / target_relmse if p.rel_variance > 0 else math.nan
    return EqualError(target_relmse, spp, p.seconds, p.relmse, p.rel_variance,
                      p.rel_bias2_ci, t, p.replicates)
