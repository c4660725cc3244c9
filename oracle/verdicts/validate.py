"""`vpt validate`'s engine: per scene, K independent Vulkan replicates against K Mitsuba replicates
(cached), judged by oracle.stats.image_test, with the suite's family-wise level split over the
scenes by Šidák. The scenes and their budgets come from the manifests (`"validate"` in `tests`,
the `validate` block): there is no second list.

Seeds: the master seed (default 1) is fixed and never re-picked; replicate k of a scene renders
with ``replicate_seed(master, k, renderer)`` on each side. The firefly clamp is off.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from oracle.stats.corrections import sidak
from oracle.stats.image_test import ImageVerdict, compare_images, pilot_weights
from oracle.stats.replicates import ReplicateResult
from scenes import load_scene
from scenes.errors import InputError
from scenes.manifest import Manifest, ValidateBudget, load_manifest
from scenes.model import Scene
from scenes.settings import RenderSettings

SCENES_DIR = Path(__file__).resolve().parents[2] / "scenes"
SUITE_ALPHA = 1e-3  # family-wise level of the whole image battery (all scenes)
MASTER_SEED = 1
PILOT_SPP = 4  # samples of the timing pilot that --budget scales from
WEIGHT_PILOT_REPLICATES = 4  # per side, each at a quarter of the test's spp
# The weight pilot's master seed is the test's plus 2^31: its Mitsuba seeds are then the test's
# plus 2^31 (the stride is odd), disjoint from them for any K < 2^31.
PILOT_SEED_OFFSET = 1 << 31


@dataclass
class ValidateOptions:
    alpha: float = SUITE_ALPHA  # over the whole suite
    master_seed: int = MASTER_SEED
    shader_dir: Path | None = None
    device: str = "lavapipe"
    budget_seconds: float | None = None  # per scene, Vulkan sampling; None: the manifest's
    scale: float = 1.0  # multiplies both sides' spp (calibration runs smaller)
    use_cache: bool = True
    cache_dir: Path | None = None
    max_clamp: float = 0.0  # the firefly clamp stays off for a verdict; on only to show its bias
    technique: str = "mis"  # the Vulkan side's env strategy: "mis", "nee" or "bsdf"
    max_bounces: int | None = None  # overrides the manifest's, on both sides (Mitsuba: B + 1)


@dataclass
class SceneReport:
    name: str
    manifest: Path
    passed: bool
    alpha: float  # this scene's level (Šidák share of the suite's)
    verdict: ImageVerdict
    vulkan: ReplicateResult
    mitsuba: ReplicateResult
    settings: dict[str, Any]
    seconds: dict[str, float]
    shader_invalid: dict[str, int]  # NaN / Inf / negative samples counted in the shader
    failures: list[str] = field(default_factory=list)  # why it failed, one line each

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "manifest": str(self.manifest),
            "passed": self.passed,
            "alpha": self.alpha,
            "failures": self.failures,
            "verdict": self.verdict.to_json(),
            "vulkan": self.vulkan.summary(),
            "mitsuba": self.mitsuba.summary(),
            "settings": self.settings,
            "seconds": self.seconds,
            "mitsuba_cache_hit": bool(self.mitsuba.info.get("cache_hit")),
            "shader_invalid": self.shader_invalid,
        }


def corpus(scenes_dir: Path = SCENES_DIR) -> list[Path]:
    """The CI corpus: every manifest whose `tests` names `validate`."""
    return [p for p in sorted(scenes_dir.glob("*.json")) if "validate" in load_manifest(p).tests]


def _budget(manifest: Manifest | None, path: Path) -> ValidateBudget:
    if manifest is None:  # a bare glTF: a modest default
        return ValidateBudget(64, 64, spp=32, replicates=16, reference_spp=64,
                              reference_replicates=16)
    if manifest.validate is None:
        raise InputError(path, "the manifest has no 'validate' budget (see scenes/README.md)")
    return manifest.validate


def vulkan_replicates(scene: Scene, settings: RenderSettings, k: int, opts: ValidateOptions,
                      context: Any) -> ReplicateResult:
    from vulkan_pt.renderer import PassOptions
    from vulkan_pt.replicates import render_replicates

    options = PassOptions(max_clamp=opts.max_clamp, shader_dir=opts.shader_dir, device=opts.device,
                          technique=opts.technique)
    return render_replicates(scene, settings, k, options, context=context, keep_images=True)


def mitsuba_replicates(scene: Scene, settings: RenderSettings, k: int,
                       opts: ValidateOptions) -> ReplicateResult:
    from reference.ground_truth import render_reference

    return render_reference(scene, settings, k, cache_dir=opts.cache_dir,
                            use_cache=opts.use_cache)


@dataclass
class ScenePlan:
    """What one scene's test renders, fixed before any test replicate is drawn: both sides'
    settings (the budget, scaled) and the image level's weights from an independent pilot."""

    name: str
    path: Path
    scene: Scene
    budget: ValidateBudget
    vulkan: RenderSettings
    mitsuba: RenderSettings
    weights: np.ndarray  # (H, W, C), see oracle.stats.image_test.pilot_weights
    pilot_seconds: float


def plan_scene(path: Path, opts: ValidateOptions, context: Any) -> ScenePlan:
    """Budget from the manifest (or --budget through a timing pilot), then the weight pilot:
    a few replicates per side at a quarter of the test's spp, seeds offset by 2^31 from the
    test's, each side's replicate variance scaled to the test's spp and K (variance ~ 1 / spp),
    restricted to pixels where the Vulkan pilot's first hit is a surface."""
    from vulkan_pt.renderer import PassOptions, Renderer

    start = time.perf_counter()
    scene, manifest = load_scene(path)
    budget = _budget(manifest, path)
    settings = RenderSettings(
        width=budget.width, height=budget.height, spp=budget.spp,
        max_bounces=(opts.max_bounces if opts.max_bounces is not None
                     else manifest.max_bounces if manifest else 8),
        seed=opts.master_seed,
        directional_lights=manifest.directional_lights if manifest else None,
    )
    pilot_seed = (opts.master_seed + PILOT_SEED_OFFSET) % (1 << 32)
    timing = Renderer(scene, replace(settings, spp=PILOT_SPP, seed=pilot_seed),
                      PassOptions(max_clamp=0.0, shader_dir=opts.shader_dir, device=opts.device),
                      context=context)
    timing.render(1)  # warm-up: the first frame pays for the pipeline and caches
    t0 = time.perf_counter()
    timing.render(PILOT_SPP)
    per_spp = (time.perf_counter() - t0) / PILOT_SPP
    surface = np.linalg.norm(timing.normal(), axis=-1) > 0
    factor = opts.scale
    if opts.budget_seconds is not None:
        factor = opts.budget_seconds / (per_spp * budget.spp * budget.replicates)
    vk = replace(settings, spp=max(1, round(budget.spp * factor)))
    mi = replace(settings, spp=max(1, round(budget.reference_spp * factor)))

    k = WEIGHT_PILOT_REPLICATES
    vk_p = replace(vk, spp=max(1, vk.spp // 4), seed=pilot_seed)
    mi_p = replace(mi, spp=max(1, mi.spp // 4), seed=pilot_seed)
    a = vulkan_replicates(scene, vk_p, k, opts, context)
    b = mitsuba_replicates(scene, mi_p, k, opts)
    var = (a.variance_of_mean * k * vk_p.spp / vk.spp / budget.replicates
           + b.variance_of_mean * k * mi_p.spp / mi.spp / budget.reference_replicates)
    weights = pilot_weights(b.mean, var) * surface[..., None]
    return ScenePlan(
        name=manifest.name if manifest else Path(path).stem, path=Path(path), scene=scene,
        budget=budget, vulkan=vk, mitsuba=mi, weights=weights,
        pilot_seconds=time.perf_counter() - start,
    )


def validate_scene(path: Path, alpha: float, opts: ValidateOptions, context: Any,
                   progress: Callable[[str], None] | None = None) -> SceneReport:
    """Validate one scene at family-wise level ``alpha``."""
    say = progress or (lambda _msg: None)
    plan = plan_scene(path, opts, context)
    name, budget = plan.name, plan.budget
    say(f"{name}: Vulkan {budget.replicates} x {plan.vulkan.spp} spp at "
        f"{plan.vulkan.width}x{plan.vulkan.height}")
    start = time.perf_counter()
    vulkan = vulkan_replicates(plan.scene, plan.vulkan, budget.replicates, opts, context)
    t_vulkan = time.perf_counter() - start
    say(f"{name}: Mitsuba {budget.reference_replicates} x {plan.mitsuba.spp} spp")
    start = time.perf_counter()
    mitsuba = mitsuba_replicates(plan.scene, plan.mitsuba, budget.reference_replicates, opts)
    t_mitsuba = time.perf_counter() - start
    start = time.perf_counter()
    verdict = compare_images(vulkan.images, mitsuba.images, alpha, plan.weights)
    t_stats = time.perf_counter() - start

    stats = vulkan.info.get("stats", {})
    shader_invalid = {k: int(stats.get(f"{k}_samples", 0)) for k in ("nan", "inf", "negative")}
    failures = []
    if verdict.p_value <= alpha:
        worst = min(verdict.levels, key=lambda lv: lv.p_value)
        failures.append(f"bias: p = {verdict.p_value:.3g} <= {alpha:.3g} (strongest at the "
                        f"{worst.level} level, {worst.worst})")
    for side, count in verdict.nonfinite.items():
        if count:
            failures.append(f"{count} non-finite replicate pixel(s) on side {side}")
    if shader_invalid["nan"] or shader_invalid["inf"]:
        failures.append(f"shader counted {shader_invalid['nan']} NaN and "
                        f"{shader_invalid['inf']} Inf sample(s)")
    return SceneReport(
        name=name,
        manifest=Path(path),
        passed=not failures,
        alpha=alpha,
        verdict=verdict,
        vulkan=vulkan,
        mitsuba=mitsuba,
        settings={"vulkan": plan.vulkan.to_json(), "mitsuba": plan.mitsuba.to_json(),
                  "replicates": budget.replicates,
                  "reference_replicates": budget.reference_replicates},
        seconds={"vulkan": t_vulkan, "mitsuba": t_mitsuba, "statistics": t_stats,
                 "pilots": plan.pilot_seconds},
        shader_invalid=shader_invalid,
        failures=failures,
    )


def scene_alpha(suite_alpha: float, n_scenes: int) -> float:
    return sidak(suite_alpha, n_scenes)


def write_maps(report: SceneReport, directory: Path) -> list[Path]:
    """Per-pixel Welch t (z map) and BH q map as EXR, plus both renderers' means."""
    from oracle.imageio import write_exr

    directory.mkdir(parents=True, exist_ok=True)
    v = report.verdict
    out = []
    for tag, image in (("z", v.pixel_t), ("q", v.pixel_q), ("vulkan", report.vulkan.mean),
                       ("mitsuba", report.mitsuba.mean)):
        path = directory / f"{report.name}_{tag}.exr"
        write_exr(path, np.asarray(image, dtype=np.float32),
                  header={"vpt_kind": f"validate-{tag}", "vpt_scene": report.name})
        out.append(path)
    return out
