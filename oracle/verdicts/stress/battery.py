"""`vpt stress`'s verdict code: the stiff-and-extreme battery (docs/stress.md). Each case is a
procedural scene (oracle/verdicts/stress/scenes.py) written with a manifest into a work folder and
judged by one or more of

- **agreement**: `validate_scene` against Mitsuba (the `vpt validate` statistics), at the case's
  Šidák share of the battery's level;
- **energy**: a closed form (a furnace, a black map, a directly seen constant) that the Vulkan
  replicates' mean over a region must meet: |measured - expected| <= tolerance + t * se, se from
  the K replicates and t Student's quantile with K - 1 degrees of freedom at the test's level
  (two-sided; one-sided for an upper bound), oracle.stats.one_sample. A tolerance is stated
  with its reason; 0 where the closed form is exact (a tolerance only lowers the level);
- **vulkan_only**: a check Mitsuba cannot make (RNG wrap-around, 10^5-frame accumulation, an
  8k x 4k map), an A/B Welch test between two Vulkan runs whose expectations must be equal.

Every case also counts the shader's NaN / Inf / negative samples; any is a failure (all inputs
are finite and non-negative). A case marked ``expected_failure`` is a power demonstration (the
firefly clamp at a tiny threshold is a bias): it passes when the battery *detects* it.

Seeds are fixed (validate's master seed 1, A/B sides at stated seeds) and never re-picked.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from engines.replicates import InvalidSamples, ReplicateResult
from oracle.executor.provenance import record
from oracle.stats.checks import CheckResult
from oracle.stats.corrections import sidak
from oracle.stats.levels import LEVELS
from oracle.stats.one_sample import t_bound
from oracle.verdicts.image.validate import ValidateOptions, validate_scene
from scenes import load_scene
from scenes.corpus import SceneSpec
from scenes.generate import write_scene
from scenes.settings import RenderSettings

# The table's, by the name oracle/cli/validate.py imports it under.
BATTERY_ALPHA = LEVELS["stress"].alpha
JUDGES = ("agreement", "energy", "vulkan_only")


@dataclass(frozen=True)
class EnergyCheck:
    """A closed form for the Vulkan mean over ``region``: "all" pixels, "surface" (first hit a
    surface) or "env" (first hit the environment)."""

    expected: float  # per channel (every case's closed form is grey)
    tolerance: float  # absolute; 0 where exact
    why: str  # where the closed form and the tolerance come from
    region: str = "all"
    kind: str = "equal"  # "equal": |m - e| <= bound; "at_most": m - e <= bound (an upper bound)


class StressCheck(Protocol):
    """A Vulkan-only check: the case, its work folder, the case's level, the shared Vulkan
    context and the shader directory under test (None: the built-in) -> its result (p_value
    None for a deterministic check)."""

    def __call__(self, case: StressCase, work: Path, alpha: float, context: Any,
                 shader_dir: Path | None = None) -> CheckResult: ...


@dataclass(frozen=True)
class StressCase:
    name: str
    group: str
    stresses: str  # what it pushes, one line
    judged_by: tuple[str, ...]  # a subset of JUDGES
    scene: Callable[[], SceneSpec] | None = None
    energy: EnergyCheck | None = None
    check: StressCheck | None = None  # Vulkan-only, with ``reason``: why Mitsuba cannot judge it
    reason: str = ""
    expected_failure: bool = False
    max_clamp: float = 0.0
    quick: bool = False  # part of the representative CI set (`--quick`, the pytest marker)

    def tests(self) -> int:
        """How many statistical tests the case makes (each gets a Šidák share)."""
        return len(self.judged_by)


@dataclass
class CaseOutcome:
    name: str
    group: str
    stresses: str
    judged_by: list[str]
    passed: bool
    expected_failure: bool
    detected: bool | None  # expected failures: did the battery see the defect
    alpha: float  # per test
    nan: int = 0
    inf: int = 0
    negative: int = 0
    energy: dict[str, Any] | None = None
    p_value: float | None = None  # the smallest of the case's tests
    mdb: float | None = None  # smallest relative bias detectable (validate's image level)
    p_values: dict[str, float] = field(default_factory=dict)  # per test: agreement, vulkan_only
    note: str = ""
    seconds: float = 0.0
    failures: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """Strict JSON: a non-finite figure (the detectable bias of a noiseless image is inf)
        becomes null, which JSON.parse in the report page can read."""
        return _finite(dict(self.__dict__))


def _finite(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, np.generic):
        return _finite(x.item())
    return x


def count_tests(cases: list[StressCase]) -> int:
    return sum(c.tests() for c in cases)


def per_test_alpha(battery_alpha: float, cases: list[StressCase]) -> float:
    """Šidák share of the battery's level for each statistical test of the run."""
    return sidak(battery_alpha, max(1, count_tests(cases)))


def write_case_scene(case: StressCase, work: Path) -> Path:
    """The case's glTF + env + manifest in ``work/NAME/``; returns the manifest."""
    assert case.scene is not None
    spec = case.scene()
    folder = work / case.name
    write_scene(replace(spec, name=case.name), folder)
    return folder / f"{case.name}.json"


def surface_mask(path: Path, context: Any, spp: int = 16) -> np.ndarray:
    """(H, W) bool at the manifest's validate size: pixels some camera sample of ``spp`` sees a
    surface in (the mean of the first hits' normals is not zero)."""
    from vulkan_pt.renderer import PassOptions, Renderer

    scene, manifest = load_scene(path)
    v = manifest.validate
    r = Renderer(scene, RenderSettings(v.width, v.height, spp, max_bounces=0, seed=0),
                 PassOptions(max_clamp=0.0), context=context)
    r.render(spp)
    return np.linalg.norm(r.normal(), axis=-1) > 0


def region_mask(surface: np.ndarray, region: str) -> np.ndarray:
    """Pixels wholly in ``region``: "surface" keeps pixels whose 3x3 neighbourhood all touch a
    surface, "env" those whose neighbourhood touches none (silhouette pixels mix both)."""
    from scipy.ndimage import binary_dilation, binary_erosion

    box = np.ones((3, 3), bool)
    if region == "surface":
        return binary_erosion(surface, box, border_value=1)
    return ~binary_dilation(surface, box)


def energy_test(check: EnergyCheck, result: ReplicateResult, mask: np.ndarray | None,
                alpha: float) -> dict[str, Any]:
    """|mean over the region - expected| <= tolerance + t se (see oracle.stats.one_sample), the
    statistic one region mean per replicate: K independent values, whatever the correlation of
    the pixels inside one replicate."""
    images = np.asarray(result.images, dtype=np.float64)  # (K, H, W, C)
    if mask is None:
        per_rep = images.mean(axis=(1, 2, 3))
    else:
        m = region_mask(mask, check.region)
        if not m.any():
            raise ValueError(f"energy region '{check.region}' is empty")
        per_rep = images[:, m, :].mean(axis=(1, 2))
    b = t_bound(per_rep, check.expected, alpha, check.tolerance, check.kind)
    return {"kind": check.kind, "measured": b.measured, "expected": b.expected,
            "tolerance": b.tolerance, "se": b.se, "dof": b.dof, "t": b.quantile,
            "bound": b.bound, "error": b.error, "passed": bool(b.passed),
            "region": check.region, "why": check.why}


def run_case(case: StressCase, work: Path, alpha: float, context: Any,
             cache_dir: Path | None = None, shader_dir: Path | None = None,
             progress: Callable[[str], None] | None = None,
             executor: Any = None) -> CaseOutcome:
    """One case at per-test level ``alpha``; its agreement replicates on ``executor`` (None:
    this process)."""
    say = progress or (lambda _m: None)
    start = time.perf_counter()
    out = CaseOutcome(case.name, case.group, case.stresses, list(case.judged_by), passed=False,
                      expected_failure=case.expected_failure, detected=None, alpha=alpha)
    notes: list[str] = []
    biased: list[str] = []  # the statistical tests that rejected
    if "agreement" in case.judged_by or "energy" in case.judged_by:
        path = write_case_scene(case, work)
        opts = ValidateOptions(max_clamp=case.max_clamp, cache_dir=cache_dir,
                               shader_dir=shader_dir, executor=executor)
        if "agreement" in case.judged_by:
            say(f"{case.name}: validate against Mitsuba")
            # Cases whose surfaces are exactly 0 (B = 0) have no noisy pixel: the relative
            # figures divide by zero there (the detectable bias is then reported as inf).
            with np.errstate(divide="ignore", invalid="ignore"):
                report = validate_scene(path, alpha, opts, context)
            vulkan = report.vulkan
            v = report.verdict
            out.p_values["agreement"], out.mdb = float(v.p_value), float(v.rel_mdb_image)
            inv = report.shader_invalid
            if v.p_value <= alpha or any(v.nonfinite.values()):
                biased.append(f"agreement p = {v.p_value:.3g}")
            notes.append(f"validate p = {v.p_value:.3g}, bias {100 * v.rel_bias:+.3f} %, "
                         f"detectable {100 * v.rel_mdb_image:.2f} %")
        else:
            vulkan, inv = _vulkan_only_replicates(path, context, shader_dir)
        out.nan, out.inf, out.negative = inv["nan"], inv["inf"], inv["negative"]
        if case.energy is not None:
            mask = None if case.energy.region == "all" else surface_mask(path, context)
            out.energy = energy_test(case.energy, vulkan, mask, alpha)
            e = out.energy
            notes.append(f"energy {e['measured']:.6g} vs {e['expected']:.6g} "
                         f"(bound {e['bound']:.3g})")
            if not e["passed"]:
                out.failures.append(f"energy: |{e['measured']:.6g} - {e['expected']:.6g}| = "
                                    f"{e['error']:.3g} > {e['bound']:.3g}")
    if case.check is not None:
        say(f"{case.name}: Vulkan-only check")
        r = case.check(case, work, alpha, context, shader_dir)
        if r.p_value is not None:
            out.p_values["vulkan_only"] = r.p_value
        out.mdb = r.mdb if out.mdb is None else out.mdb
        for key in ("nan", "inf", "negative"):
            setattr(out, key, getattr(out, key) + int(r.invalid.get(key, 0)))
        out.extra.update(r.details)
        notes.append(r.summary)
        if not r.passed:
            if r.p_value is not None and r.p_value <= alpha:
                biased.append(f"Vulkan-only A/B p = {r.p_value:.3g}")
            else:
                out.failures.append(r.summary)
    out.p_value = min(out.p_values.values()) if out.p_values else None
    found_bias = bool(biased)
    if found_bias and not case.expected_failure:
        out.failures.append(f"bias: {', '.join(biased)} <= {alpha:.3g}")
    if out.nan or out.inf or out.negative:
        out.failures.append(f"shader counted {out.nan} NaN, {out.inf} Inf and {out.negative} "
                            "negative sample(s)")
    if case.expected_failure:
        out.detected = found_bias
        if not found_bias:
            out.failures.append("expected failure not detected: the battery lacks the power")
    out.passed = not out.failures
    out.note = "; ".join(n for n in notes if n)
    out.seconds = time.perf_counter() - start
    return out


def _vulkan_only_replicates(path: Path, context: Any,
                            shader_dir: Path | None) -> tuple[ReplicateResult, dict[str, int]]:
    """The manifest's Vulkan budget, without Mitsuba (energy-only cases)."""
    from vulkan_pt.renderer import PassOptions
    from vulkan_pt.replicates import render_replicates

    scene, manifest = load_scene(path)
    v = manifest.validate
    settings = RenderSettings(v.width, v.height, v.spp, max_bounces=manifest.max_bounces,
                              seed=1, directional_lights=manifest.directional_lights)
    res = render_replicates(scene, settings, v.replicates,
                            PassOptions(max_clamp=0.0, shader_dir=shader_dir), context=context,
                            keep_images=True)
    return res, (res.invalid_samples or InvalidSamples()).as_dict()


def provenance() -> dict[str, Any]:
    """What a battery run was made with (oracle/executor/provenance.py) and its master seed."""
    return record(master_seed=ValidateOptions().master_seed)
