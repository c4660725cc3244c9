"""`vpt validate`'s verdict: per scene, K independent replicates of the engine under test (the
built-in pass by default, any engine behind the seam: engines/) against K Mitsuba replicates
(cached), judged by oracle.stats.image_test, with the suite's family-wise level split over the
scenes by Šidák. The Vulkan replicates arrive in batches and the sequential test of
oracle.stats.sequential looks after each: a scene stops at the first look that rejects, and
passes only after the last. The scenes and their budgets come from the manifests (`"validate"`
in `tests`, the `validate` block): there is no second list.

Where the replicates render is the executor's business (``ValidateOptions.executor``: this
process by default, or a Dask cluster; oracle.verdicts.image.jobs): the verdict is the same.

Seeds: the master seed (default 1) is fixed and never re-picked; replicate k of a scene renders
with ``replicate_seed(master, k, renderer)`` on each side. The firefly clamp is off.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from engines.contract import Engine, EngineConfig, ReplicateRange, invalid_samples, sum_counters
from engines.registry import DEFAULT_ENGINE, make_engine
from engines.replicates import InvalidSamples, ReplicateResult
from oracle.executor.assemble import assemble, split
from oracle.executor.executors import Executor, LocalExecutor
from oracle.executor.jobs import seed_context
from oracle.executor.provenance import Provenance, local
from oracle.stats.allocation import SAMPLE_COST, Allocation, allocate
from oracle.stats.corrections import sidak
from oracle.stats.image_test import ImageVerdict, pilot_weights
from oracle.stats.levels import LEVELS
from oracle.stats.sequential import SequentialTest, SequentialVerdict, look_schedule
from oracle.verdicts.image.jobs import Bars, Reference, SceneJobs, chunk, gather, stream
from scenes import CORPUS_DIR, load_scene
from scenes.errors import InputError
from scenes.manifest import Manifest, ValidateBudget, load_manifest
from scenes.model import Scene
from scenes.settings import DEFAULT_HEIGHT, DEFAULT_WIDTH, RenderSettings, resolve_settings

SCENES_DIR = CORPUS_DIR
SUITE_ALPHA = LEVELS["image"].alpha  # family-wise, the whole image battery (all scenes)
MASTER_SEED = 1
PILOT_SPP = 4  # samples of the surface pilot (after one warm-up frame): the mask of surfaces
WEIGHT_PILOT_REPLICATES = 4  # per side, each at a quarter of the test's spp
# The weight pilot's master seed is the test's plus 2^31: its Mitsuba seeds are then the test's
# plus 2^31 (the stride is odd), disjoint from them for any K < 2^31.
PILOT_SEED_OFFSET = 1 << 31
SCENE_CAP_SECONDS = 30.0  # nominal (oracle.stats.allocation.SAMPLE_COST) per scene, --target-mdb


@dataclass
class ValidateOptions:
    alpha: float = SUITE_ALPHA  # over the whole suite
    master_seed: int = MASTER_SEED
    shader_dir: Path | None = None
    device: str = "lavapipe"
    # Per scene, nominal seconds of Vulkan sampling (oracle.stats.allocation.SAMPLE_COST, never a
    # timing, so the budget is the same on a busy machine); None: the manifest's.
    budget_seconds: float | None = None
    scale: float = 1.0  # multiplies both sides' spp (calibration runs smaller)
    use_cache: bool = True
    cache_dir: Path | None = None
    max_clamp: float = 0.0  # the firefly clamp stays off for a verdict; on only to show its bias
    technique: str = "mis"  # the Vulkan side's env strategy: "mis", "nee" or "bsdf"
    max_bounces: int | None = None  # overrides the manifest's, on both sides (Mitsuba: B + 1)
    sampler: str = "sobol"  # the Vulkan side's sample generator: "sobol" or "pcg" (USE_PCG)
    # Size both sides' spp from the pilot to this relative detectable bias of the image level
    # (oracle.stats.allocation), within budget_seconds (nominal) or SCENE_CAP_SECONDS.
    target_mdb: float | None = None
    # Where the test's replicates render (oracle.executor): None is this process, one job after
    # the other, on the caller's context; a DaskExecutor spreads them over a cluster.
    executor: Executor | None = None
    # The engine under test, by registry spec ("vpt", "files:DIR", ...; engines.registry).
    engine: str = DEFAULT_ENGINE
    # Progress bars on stderr for what renders (the pilots, the reference, the test side); None
    # shows none (a library caller's default; the command's shows them on a terminal).
    bars: Bars | None = None

    def engine_config(self) -> EngineConfig:
        """The side under test's options as a job carries them."""
        return EngineConfig(max_clamp=self.max_clamp, device=self.device,
                            technique=self.technique, sampler=self.sampler,
                            shader_dir=str(self.shader_dir.resolve()) if self.shader_dir else None)

    def engine_under_test(self) -> Engine:
        return make_engine(self.engine, self.engine_config())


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
    sequential: SequentialVerdict | None = None  # the looks taken (verdict: the last one's)

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "manifest": str(self.manifest),
            "passed": self.passed,
            "alpha": self.alpha,
            "failures": self.failures,
            "verdict": self.verdict.to_json(),
            "sequential": self.sequential.to_json() if self.sequential else None,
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
    if manifest is None:  # a bare glTF: a modest default, at the default image size
        return ValidateBudget(DEFAULT_WIDTH, DEFAULT_HEIGHT, spp=32, replicates=16,
                              reference_spp=64, reference_replicates=16)
    if manifest.validate is None:
        raise InputError(path, "the manifest has no 'validate' budget (see scenes/README.md)")
    return manifest.validate


def vulkan_replicates(scene: Scene, settings: RenderSettings, k: int, opts: ValidateOptions,
                      context: Any, first: int = 0) -> ReplicateResult:
    """The built-in pass's replicates ``first`` .. ``first + k - 1`` of an in-memory scene
    (seeds as one run of ``first + k`` draws), whatever engine ``opts`` names."""
    from vulkan_pt.engine import pass_options
    from vulkan_pt.replicates import render_replicates

    return render_replicates(scene, settings, k, pass_options(opts.engine_config()),
                             context=context, keep_images=True, first=first)


def engine_replicates(path: Path, settings: RenderSettings, k: int, opts: ValidateOptions,
                      context: Any = None, first: int = 0,
                      progress: Callable[[int], None] | None = None) -> ReplicateResult:
    """Replicates ``first`` .. ``first + k - 1`` of the scene file by the engine under test,
    in this process. With ``progress`` (told the replicates done, 0 first) they render one at
    a time: the same images, since replicate k depends only on k."""
    if context is not None:
        seed_context(opts.device, context)
    engine = opts.engine_under_test()
    scene = Path(path).resolve()
    if progress is None:
        rendered = engine.render_range(scene, settings, first, first + k)
    else:
        progress(0)
        parts = []
        for i in range(first, first + k):
            parts.append(engine.render_range(scene, settings, i, i + 1))
            progress(i + 1 - first)
        rendered = ReplicateRange([s for r in parts for s in r.seeds],
                                  np.concatenate([r.images for r in parts]),
                                  [t for r in parts for t in r.seconds],
                                  sum_counters([r.counters for r in parts]))
    return ReplicateResult.from_images(
        "vulkan", rendered.images, rendered.seeds, settings.spp, rendered.seconds,
        info=engine.info(rendered.counters), keep_images=True,
        invalid_samples=invalid_samples(rendered.counters))


def unsupported(paths: list[Path], opts: ValidateOptions) -> dict[Path, str]:
    """The scenes the engine under test cannot render, with its reason: skipped, never judged
    (the suite's level is still split over every scene named, so skipping never loosens it)."""
    engine = opts.engine_under_test()
    out = {}
    for path in paths:
        scene, _ = load_scene(path)
        reason = engine.unsupported(Path(path).resolve(), scene)
        if reason:
            out[path] = reason
    return out


def mitsuba_replicates(scene: Scene, settings: RenderSettings, k: int, opts: ValidateOptions,
                       progress: Callable[[int], None] | None = None) -> ReplicateResult:
    from reference.ground_truth import render_reference

    return render_reference(scene, settings, k, cache_dir=opts.cache_dir,
                            use_cache=opts.use_cache, progress=progress)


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
    sizing: Allocation | None = None  # with --target-mdb: the sized budget and its prediction


def _pilot_variance(a: ReplicateResult, b: ReplicateResult, spp_a: int, spp_b: int,
                    k_a: int, k_b: int) -> np.ndarray:
    """Each pixel's variance of the test's difference of means, both sides, from the pilot's
    replicates scaled to the test's spp and K (variance ~ 1 / spp)."""
    return (a.variance_of_mean * a.replicates * a.spp / spp_a / k_a
            + b.variance_of_mean * b.replicates * b.spp / spp_b / k_b)


def size_budget(a: ReplicateResult, b: ReplicateResult, weights: np.ndarray,
                budget: ValidateBudget, alpha: float, target: float,
                cap_seconds: float) -> Allocation:
    """Both sides' spp for a relative detectable bias ``target`` of the image level at the
    sequential test's last look, from the pilot replicates' image statistic (weighted as the
    test will be): each side's per-sample relative sd, Neyman-allocated with nominal costs."""
    wsum = np.maximum(weights.sum(axis=(0, 1)), 1e-300)

    def stat(r: ReplicateResult) -> np.ndarray:  # (K, C) per-replicate image statistic
        return (np.asarray(r.images, dtype=np.float64) * weights).sum(axis=(1, 2)) / wsum

    sa, sb = stat(a), stat(b)
    ref = np.abs(sb.mean(axis=0))
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = [(float(sa[:, c].std(ddof=1) * np.sqrt(a.spp) / ref[c]),
                float(sb[:, c].std(ddof=1) * np.sqrt(b.spp) / ref[c])) for c in range(sa.shape[1])]
    last = look_schedule(budget.replicates, budget.reference_replicates, alpha)[-1].level
    per_test = sidak(sidak(last, 3), sa.shape[1])  # the image level's, per channel
    return allocate(rel, (budget.replicates, budget.reference_replicates),
                    budget.width * budget.height, target, per_test, cap_seconds)


def scene_budget(path: Path, opts: ValidateOptions
                 ) -> tuple[Scene, Manifest | None, ValidateBudget, RenderSettings]:
    """The scene, its manifest, its validate budget and its test settings at that budget (the
    master seed, unscaled spp)."""
    scene, manifest = load_scene(path)
    budget = _budget(manifest, path)
    settings = resolve_settings(manifest, width=budget.width, height=budget.height,
                                spp=budget.spp, max_bounces=opts.max_bounces,
                                seed=opts.master_seed, subject=path)
    return scene, manifest, budget, settings


@dataclass(frozen=True)
class EngineRequests:
    """What one scene's verdict asks of the engine under test, fixed before anything renders
    (the hand budget; --target-mdb sizes the test's spp from the pilot's outcome): the surface
    mask's pilot, the weight pilot's replicates [0, pilot_replicates) and the test's
    [0, replicates), each at its settings (whose seed is the request's master seed)."""

    name: str
    path: Path
    surface: RenderSettings
    pilot: RenderSettings
    pilot_replicates: int
    test: RenderSettings
    replicates: int
    reference: RenderSettings  # Mitsuba's side, for the record


def budget_sides(budget: ValidateBudget, settings: RenderSettings,
                 opts: ValidateOptions) -> tuple[RenderSettings, RenderSettings]:
    """Both sides' test settings at the budget (scaled, or --budget in nominal seconds)."""
    factor = opts.scale
    if opts.budget_seconds is not None:  # nominal, not timed: a busy machine gets the same spp
        per_spp = SAMPLE_COST["vulkan"] * budget.width * budget.height
        factor = opts.budget_seconds / (per_spp * budget.spp * budget.replicates)
    return (replace(settings, spp=max(1, round(budget.spp * factor))),
            replace(settings, spp=max(1, round(budget.reference_spp * factor))))


def pilot_seed(opts: ValidateOptions) -> int:
    return (opts.master_seed + PILOT_SEED_OFFSET) % (1 << 32)


def pilot_settings(test: RenderSettings, seed: int) -> RenderSettings:
    """A weight pilot's settings: a quarter of the test's spp, the pilot's master seed."""
    return replace(test, spp=max(1, test.spp // 4), seed=seed)


def engine_requests(path: Path, opts: ValidateOptions) -> EngineRequests:
    """The requests plan_scene and the scene's jobs will make of the engine under test."""
    _, manifest, budget, settings = scene_budget(path, opts)
    vk, mi = budget_sides(budget, settings, opts)
    seed = pilot_seed(opts)
    return EngineRequests(
        name=manifest.name if manifest else Path(path).stem, path=Path(path),
        surface=replace(settings, spp=PILOT_SPP, seed=seed), pilot=pilot_settings(vk, seed),
        pilot_replicates=WEIGHT_PILOT_REPLICATES, test=vk, replicates=budget.replicates,
        reference=mi)


def plan_scene(path: Path, opts: ValidateOptions, context: Any,
               alpha: float | None = None) -> ScenePlan:
    """Budget from the manifest (or --budget in nominal seconds), then the weight pilot:
    a few replicates per side at a quarter of the test's spp, seeds offset by 2^31 from the
    test's, each side's replicate variance scaled to the test's spp and K (variance ~ 1 / spp),
    restricted to pixels where the engine's first hit is a surface (engine.surface_mask)."""
    start = time.perf_counter()
    scene, manifest, budget, settings = scene_budget(path, opts)
    name = manifest.name if manifest else Path(path).stem
    seed = pilot_seed(opts)
    if context is not None:
        seed_context(opts.device, context)
    engine = opts.engine_under_test()
    surface = engine.surface_mask(Path(path).resolve(), scene,
                                  replace(settings, spp=PILOT_SPP, seed=seed))
    if surface is None:  # the engine cannot say: every pixel counts
        surface = np.ones((settings.height, settings.width), dtype=bool)
    vk, mi = budget_sides(budget, settings, opts)

    k = WEIGHT_PILOT_REPLICATES
    vk_p, mi_p = pilot_settings(vk, seed), pilot_settings(mi, seed)
    bars = opts.bars or Bars(disable=True)
    label = bars.label(name)
    with bars.counting(f"{label} pilot {opts.engine}", k) as tell:
        a = engine_replicates(path, vk_p, k, opts, context, progress=tell)
    with bars.counting(f"{label} pilot mitsuba", k) as tell:
        b = mitsuba_replicates(scene, mi_p, k, opts, progress=tell)
    kv, km = budget.replicates, budget.reference_replicates
    weights = pilot_weights(b.mean, _pilot_variance(a, b, vk.spp, mi.spp, kv, km))
    weights = weights * surface[..., None]
    sizing = None
    if opts.target_mdb is not None:
        # Sized on the hand budget's weights, then weighted again for the sized split.
        level = alpha if alpha is not None else scene_alpha(opts.alpha, len(corpus()))
        cap = opts.budget_seconds if opts.budget_seconds is not None else SCENE_CAP_SECONDS
        sizing = size_budget(a, b, weights, budget, level, opts.target_mdb, cap)
        vk, mi = replace(vk, spp=sizing.spp[0]), replace(mi, spp=sizing.spp[1])
        weights = pilot_weights(b.mean, _pilot_variance(a, b, vk.spp, mi.spp, kv, km))
        weights = weights * surface[..., None]
    return ScenePlan(
        name=name, path=Path(path), scene=scene,
        budget=budget, vulkan=vk, mitsuba=mi, weights=weights,
        pilot_seconds=time.perf_counter() - start, sizing=sizing,
    )


def executor_for(opts: ValidateOptions, context: Any) -> Executor:
    """The options' executor, else this process on the caller's context."""
    return opts.executor or LocalExecutor(context=context, device=opts.device)


def provenance(side: str, opts: ValidateOptions | None = None) -> Provenance:
    """What this process renders ``side`` with: the jobs' expected provenance (the engine under
    test's line; the Mitsuba variant is chosen first, cuda_ad_rgb for a run on the GPU)."""
    if side == "vulkan":
        assert opts is not None
        return local(vulkan_driver=opts.engine_under_test().provenance())
    return local(mitsuba=True)


def init_reference(device: str) -> None:
    """Choose this process's Mitsuba variant for a run on ``device`` before anything renders."""
    from reference.mitsuba_env import init_mitsuba, variant_for_device

    init_mitsuba(variant_for_device(device))


def start_scene(path: Path, alpha: float, opts: ValidateOptions, context: Any,
                progress: Callable[[str], None] | None = None) -> SceneJobs:
    """Plan one scene (pilots, here) and lay out its jobs: the reference, then the looks."""
    say = progress or (lambda _msg: None)
    init_reference(opts.device)
    plan = plan_scene(path, opts, context, alpha)
    budget = plan.budget
    say(f"{plan.name}: Mitsuba {budget.reference_replicates} x {plan.mitsuba.spp} spp, Vulkan "
        f"{budget.replicates} x {plan.vulkan.spp} spp at {plan.vulkan.width}x"
        f"{plan.vulkan.height}")
    label = opts.bars.label(plan.name) if opts.bars else plan.name
    reference = Reference(Path(path).resolve(), plan.scene, plan.mitsuba,
                          budget.reference_replicates, provenance("mitsuba"), opts.cache_dir,
                          opts.use_cache, label=f"{plan.name} reference", bars=opts.bars,
                          bar=f"{label} mitsuba reference")
    test = SequentialTest(budget.replicates, budget.reference_replicates, alpha, plan.weights)
    return SceneJobs(plan.name, Path(path).resolve(), plan.vulkan, test, reference,
                     opts.engine_config(), provenance("vulkan", opts), plan=plan, say=say,
                     engine=opts.engine, bars=opts.bars, bar=f"{label} {opts.engine}")


def replicate_sets(plan: ScenePlan, side: str, masters: list[int], opts: ValidateOptions,
                   context: Any) -> list[ReplicateResult]:
    """The scene's test replicates (the budget's K) of ``side`` under each master seed, all
    submitted at once: what calibration compares A/A. Mitsuba's come from the cache as
    validate's do."""
    executor = executor_for(opts, context)
    if side == "vulkan":
        groups = [split(plan.path.resolve(), "vulkan", replace(plan.vulkan, seed=m), 0,
                        plan.budget.replicates,
                        chunk(plan.budget.replicates, executor.parallelism),
                        provenance("vulkan", opts), opts.engine_config(), plan.name,
                        opts.engine)
                  for m in masters]
        batches = gather(executor, [j for g in groups for j in g])
        out, i = [], 0
        for g in groups:
            out.append(assemble(batches[i:i + len(g)]))
            i += len(g)
        return out
    init_reference(opts.device)
    refs = [Reference(plan.path.resolve(), plan.scene, replace(plan.mitsuba, seed=m),
                      plan.budget.reference_replicates, provenance("mitsuba"), opts.cache_dir,
                      opts.use_cache, label=plan.name) for m in masters]
    for ref in refs:
        ref.prepare(executor.parallelism)
    owner = {j: ref for ref in refs for j in ref.jobs}
    for batch in gather(executor, list(owner)):
        owner[batch.job].feed(batch)
    return [ref.result for ref in refs]


def validate_scenes(paths: list[Path], alpha: float, opts: ValidateOptions, context: Any,
                    progress: Callable[[str], None] | None = None) -> Iterator[SceneReport]:
    """Each scene's report, in order, as the scenes decide. On an executor of several workers the
    next scene is planned and submitted while this one's jobs render."""
    executor = executor_for(opts, context)
    ahead = 1 if executor.parallelism == 1 else 2
    starts = ((lambda p=p: start_scene(p, alpha, opts, context, progress)) for p in paths)
    for run in stream(starts, executor, ahead, opts.bars):
        yield scene_report(run, alpha)


def validate_scene(path: Path, alpha: float, opts: ValidateOptions, context: Any,
                   progress: Callable[[str], None] | None = None) -> SceneReport:
    """Validate one scene at family-wise level ``alpha``."""
    return next(validate_scenes([path], alpha, opts, context, progress))


def scene_report(run: SceneJobs, alpha: float) -> SceneReport:
    """The verdict of a decided scene and why it failed, one line a reason."""
    plan: ScenePlan = run.plan
    budget = plan.budget
    vulkan, mitsuba, sequential = run.result()
    verdict = sequential.verdict

    shader_invalid = (vulkan.invalid_samples or InvalidSamples()).as_dict()
    failures = []
    last = sequential.looks[-1]
    if last.p_value <= last.look.level:
        worst = min(verdict.levels, key=lambda lv: lv.p_value)
        failures.append(f"bias: p = {verdict.p_value:.3g} <= {last.look.level:.3g} at look "
                        f"{len(sequential.looks)} of {len(sequential.planned)} "
                        f"({last.look.replicates[0]} replicates; sequential p = "
                        f"{sequential.p_value:.3g}, scene level {alpha:.3g}; strongest at the "
                        f"{worst.level} level, {worst.worst})")
    for side, renderer in (("a", "vulkan"), ("b", "mitsuba")):  # compare_images' a and b
        if verdict.nonfinite[side]:
            failures.append(f"{verdict.nonfinite[side]} non-finite replicate pixel(s) on the "
                            f"{renderer} side")
    if shader_invalid["nan"] or shader_invalid["inf"]:
        failures.append(f"shader counted {shader_invalid['nan']} NaN and "
                        f"{shader_invalid['inf']} Inf sample(s)")
    return SceneReport(
        name=plan.name,
        manifest=plan.path,
        passed=not failures,
        alpha=alpha,
        verdict=verdict,
        vulkan=vulkan,
        mitsuba=mitsuba,
        settings={"vulkan": plan.vulkan.to_json(), "mitsuba": plan.mitsuba.to_json(),
                  "replicates": budget.replicates,
                  "reference_replicates": budget.reference_replicates,
                  "replicates_used": vulkan.replicates,
                  "sizing": ({**plan.sizing.to_json(),
                              "achieved_rel_mdb": verdict.rel_mdb_image}
                             if plan.sizing else None)},
        # render seconds summed over the jobs used, wherever they ran
        seconds={"vulkan": run.vulkan_seconds(), "mitsuba": run.reference.seconds,
                 "statistics": run.statistics_seconds, "pilots": plan.pilot_seconds},
        shader_invalid=shader_invalid,
        failures=failures,
        sequential=sequential,
    )


def scene_alpha(suite_alpha: float, n_scenes: int) -> float:
    return sidak(suite_alpha, n_scenes)


def write_maps(report: SceneReport, directory: Path) -> list[Path]:
    """Per-pixel Welch t (z map) and BH q map as EXR, plus both renderers' means."""
    from oracle.executor.provenance import exr_attributes
    from oracle.imageio import write_exr

    directory.mkdir(parents=True, exist_ok=True)
    v = report.verdict
    out = []
    for tag, image in (("z", v.pixel_t), ("q", v.pixel_q), ("vulkan", report.vulkan.mean),
                       ("mitsuba", report.mitsuba.mean)):
        path = directory / f"{report.name}_{tag}.exr"
        write_exr(path, np.asarray(image, dtype=np.float32),
                  header=exr_attributes(kind=f"validate-{tag}", scene=report.name))
        out.append(path)
    return out
