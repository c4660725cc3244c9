"""The false-alarm levels, in one table: for each family of tests, its family-wise level, how that
level is split among the family's tests, and what the family is. Every verdict, command default
and test reads its level from here (``LEVELS[family].alpha``); `vpt levels` prints the table.

A level is decided once, here: a module that needs one imports this table rather than writing
the number, so a change of level is one edit and shows in `vpt levels` and docs/validation.md.
The split is described, not computed: the counts (scenes, grid points, maps) belong to the
modules that own them, which apply the split with oracle.stats.corrections.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from types import MappingProxyType
from typing import Any


@dataclass(frozen=True)
class Level:
    family: str  # the key in LEVELS
    alpha: float  # family-wise false-alarm level
    split: str  # how alpha is shared among the family's tests
    description: str  # which tests make up the family, and who reads the level

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


_ROWS = (
    Level("image", 1e-3,
          "Šidák over the corpus's scenes; in a scene over the 3 levels, the channels and tiles "
          "(BH over pixels); O'Brien–Fleming spending over the looks",
          "`vpt validate`'s image battery over the whole corpus (also `vpt calibrate --alpha` "
          "and `vpt mutants`)"),
    Level("rosetta", 1e-3,
          "Šidák over scenes x panels x 3 channels (one-sample t per panel and channel)",
          "the Rosetta convention scenes against their closed forms "
          "(oracle.verdicts.loader.rosetta)"),
    Level("stress", 1e-3,
          "Šidák over the run's statistical tests (agreement, energy and Vulkan-only A/B)",
          "`vpt stress`'s battery, and the stress cases `vpt validate --shader-dir` runs"),
    Level("chi2_grid", 0.01,
          "Šidák over the whole grid's points (a filtered run keeps the whole grid's share)",
          "the BRDF sampling chi-square grid: `vpt chi2` and the chi2_* shader checks"),
    Level("brdf_albedo", 0.01,
          "Šidák over points x 3 channels, per check (z-tests)",
          "the BRDF albedo checks: sampler mean weight against quadrature (albedo_mc) and GLSL "
          "against Mitsuba's plugin (albedo_mitsuba)"),
    Level("env", 0.01,
          "Šidák over the sampling maps, per test (texel, direction chi-square); the 8k x 4k "
          "map's texel chi-square alone at the full level",
          "the environment-sampling chi-square checks (`vpt checks`, the env_* shader checks)"),
    Level("sampler", 0.01,
          "Šidák over the check's cases (pixels, frames or sequences), per check",
          "the sample generator's uniformity checks (sampler_uniformity_*, "
          "sampler_renderer_sequence)"),
    Level("calibration_ks", 1e-3,
          "none: each KS test (a calibration's image, tile and scene p-values) at this level",
          "`vpt calibrate --ks-level`: p-value uniformity is rejected below this KS p-value"),
)

# Read-only, so that no consumer can change a level for the others at run time.
LEVELS: MappingProxyType[str, Level] = MappingProxyType({row.family: row for row in _ROWS})
