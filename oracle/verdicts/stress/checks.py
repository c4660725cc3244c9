"""The stress battery's Vulkan-only checks: what Mitsuba cannot judge (the pass's own RNG range,
its float32 running average over 10^5 frames, an 8k x 4k map at CI cost, the loader's refusals).
Each statistical check is an A/B Welch test between two Vulkan runs whose expectations must be
equal (`oracle.stats.image_test.compare_images`, the validate statistics, A/A form)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import t as student_t

from engines.replicates import InvalidSamples
from oracle.stats.checks import CheckResult
from oracle.stats.image_test import compare_images
from oracle.verdicts.stress.battery import StressCase, StressCheck
from oracle.verdicts.stress.scenes import baked_trio, env_sun, rough_trio, sky, spheres
from scenes import load_scene
from scenes import procedural as pg
from scenes.errors import InputError
from scenes.generate import write_scene
from scenes.model import EnvMap, Scene
from scenes.settings import RenderSettings

U32 = 1 << 32


@dataclass(frozen=True)
class Side:
    """K replicates of one Vulkan run: replicate k renders with ``seeds[k]`` and starts its
    frame seed at ``frame_seeds[k]`` (mod 2^32: the pass's frame seed is a uint32)."""

    seeds: Sequence[int]
    frame_seeds: Sequence[int]


def render_side(scene: Scene, settings: RenderSettings, side: Side, context: Any,
                shader_dir: Path | None = None) -> tuple[np.ndarray, dict[str, int]]:
    from vulkan_pt.renderer import PassOptions, Renderer

    r = Renderer(scene, settings, PassOptions(max_clamp=0.0, shader_dir=shader_dir),
                 context=context)
    images, invalid = [], InvalidSamples()
    for seed, frame_seed in zip(side.seeds, side.frame_seeds, strict=True):
        r.apply_settings(RenderSettings(**{**settings.to_json(), "seed": int(seed)}))
        r.frame_seed = int(frame_seed) % U32
        stats = r.render(settings.spp)
        images.append(r.accumulation().astype(np.float64))
        invalid += stats.invalid_samples
    return np.asarray(images), invalid.as_dict()


def ab_test(a: np.ndarray, b: np.ndarray, alpha: float) -> tuple[float, float, bool]:
    """(p, detectable relative bias, passed) of the A/A form of the validate statistics."""
    v = compare_images(a, b, alpha)
    return float(v.p_value), float(v.rel_mdb_image), bool(v.p_value > alpha)


def _trio_scene(work: Path, name: str, env: np.ndarray | None = None) -> Scene:
    spec = spheres(name, rough_trio(), sky() if env is None else env, "A/B scene")
    write_scene(spec, work / name)
    scene, _ = load_scene(work / name / f"{name}.json")
    return scene


def _add(total: dict[str, int], more: dict[str, int]) -> dict[str, int]:
    return {k: total.get(k, 0) + more.get(k, 0) for k in ("nan", "inf", "negative")}


# -- RNG range -------------------------------------------------------------------------------------


def rng_wrap(case: StressCase, work: Path, alpha: float, context: Any,
             shader_dir: Path | None = None) -> CheckResult:
    """Render seeds and frame seeds straddling 2^31 and 2^32 (the accumulation's frame seed wraps
    mid-run) against ordinary ones: the same expectation, so A/B must pass."""
    scene = _trio_scene(work, case.name)
    spp, k = 16, 16
    settings = RenderSettings(24, 24, spp, max_bounces=3, seed=0)
    half = k // 2
    seeds_a = [(1 << 31) - half // 2 + i for i in range(half)] + [U32 - 1 - i for i in range(half)]
    frames_a = [(1 << 31) - spp // 2] * half + [U32 - spp // 2] * half
    a, inv_a = render_side(scene, settings,
                           Side(seeds_a, frames_a), context, shader_dir)
    b, inv_b = render_side(scene, settings,
                           Side([1000 + i for i in range(k)], [0] * k), context, shader_dir)
    p, mdb, ok = ab_test(a, b, alpha)
    bad_seed = _seed_refused()
    note = (f"seeds 2^31-4..2^31+3 and 2^32-8..2^32-1, frame seeds wrapping mid-accumulation vs "
            f"ordinary seeds: A/B p = {p:.3g}, detectable {100 * mdb:.2f} %; "
            f"RenderSettings(seed=2^32): {bad_seed}")
    return CheckResult(case.name, ok and bad_seed.startswith("refused"), note, p_value=p, mdb=mdb,
                       invalid=_add(inv_a, inv_b))


def _seed_refused() -> str:
    try:
        RenderSettings(8, 8, 1, seed=U32).validate()
    except InputError as e:
        return f"refused ({e})"
    return "accepted (the shaders' seed is a uint32: it must be refused)"


# -- scale and position ---------------------------------------------------------------------------


def scale_invariance(scale: float) -> StressCheck:
    def check(case: StressCase, work: Path, alpha: float, context: Any,
              shader_dir: Path | None = None) -> CheckResult:
        scaled = spheres(case.name + "_scaled", rough_trio(), sky(), "scaled", scale=scale,
                         floor=True)
        unit = spheres(case.name + "_unit", rough_trio(), sky(), "unit", floor=True)
        return _translated_pair(case, work, alpha, context, scaled, unit, f"scale {scale:g}",
                                shader_dir)

    return check


def offset_invariance(offset: float) -> StressCheck:
    def check(case: StressCase, work: Path, alpha: float, context: Any,
              shader_dir: Path | None = None) -> CheckResult:
        return _translated_pair(case, work, alpha, context,
                                baked_trio(case.name + "_far", offset),
                                baked_trio(case.name + "_near", 0.0), f"offset {offset:g}",
                                shader_dir)

    return check


def _translated_pair(case: StressCase, work: Path, alpha: float, context: Any, a_spec: Any,
                     b_spec: Any, what: str, shader_dir: Path | None = None) -> CheckResult:
    """Two scenes that are one geometry, scaled or translated (camera and znear with it), must
    give the same image in expectation: A/B. Three spheres on a floor, so a wrong ray-origin
    offset shows as light leaking into or shadow missing from the contacts."""
    scenes = []
    for spec in (a_spec, b_spec):
        write_scene(spec, work / spec.name)
        scenes.append(load_scene(work / spec.name / f"{spec.name}.json")[0])
    k = 16
    settings = RenderSettings(32, 32, 16, max_bounces=4, seed=0)
    a, inv_a = render_side(scenes[0], settings, Side([300 + i for i in range(k)], [0] * k), context,
                           shader_dir)
    b, inv_b = render_side(scenes[1], settings, Side([400 + i for i in range(k)], [0] * k), context,
                           shader_dir)
    p, mdb, ok = ab_test(a, b, alpha)
    note = (f"{what} vs the same geometry at scale 1 at the origin: A/B p = {p:.3g}, "
            f"bias {_rel_bias(a, b):+.3f} %, detectable {100 * mdb:.2f} %")
    return CheckResult(case.name, ok, note, p_value=p, mdb=mdb, invalid=_add(inv_a, inv_b))


def _rel_bias(a: np.ndarray, b: np.ndarray) -> float:
    return 100.0 * (float(a.mean()) - float(b.mean())) / float(b.mean())


# -- long accumulation -----------------------------------------------------------------------------


def long_accumulation(frames: int) -> StressCheck:
    def check(case: StressCase, work: Path, alpha: float, context: Any,
              shader_dir: Path | None = None) -> CheckResult:
        return _long_accumulation(case, work, alpha, context, frames, shader_dir)

    return check


def long_run_p_value(long_mean: float, replicate_means: np.ndarray, replicate_spp: int,
                     frames: int) -> float:
    """Two-sided p of one long run's mean against k short replicates' means: the long run's
    variance is the replicates' per-replicate variance scaled by spp (replicate_spp / frames),
    so both sides share one variance estimate on k - 1 degrees of freedom (Student's t)."""
    k = len(replicate_means)
    s2 = float(np.var(replicate_means, ddof=1))
    se = math.sqrt(s2 * replicate_spp / frames + s2 / k)
    t = (long_mean - float(np.mean(replicate_means))) / se if se > 0 else 0.0
    return float(2 * student_t.sf(abs(t), df=k - 1))


def _long_accumulation(case: StressCase, work: Path, alpha: float, context: Any,
                       frames: int, shader_dir: Path | None = None) -> CheckResult:
    """One 8x8 render of ``frames`` samples per pixel (float32 running mean, frame seed started
    at 2^32 - frames / 2 so it wraps) against 16 independent 256-spp replicates. The corner
    pixels see the constant env directly, every sample exactly 1: their running mean must stay
    1 to float precision. The image mean is tested with t = (A - B) / sqrt(var_A + var_B),
    var_A = the replicates' per-replicate variance x 256 / frames (variance falls at least as
    1 / spp for randomised QMC, so var_A is over-estimated: conservative), var_B = that variance
    / 16. Both terms are one estimated variance, s^2 on k - 1 = 15 degrees of freedom, times
    constants, so t is Student's t on 15 degrees of freedom, not a normal deviate: at the
    battery's per-case level the normal tail is several times too thin."""
    from vulkan_pt.renderer import PassOptions, Renderer

    name = case.name
    spec = spheres(name, [rough_trio()[0]], np.ones((8, 16, 3), np.float32), "long run")
    write_scene(spec, work / name)
    scene, _ = load_scene(work / name / f"{name}.json")
    size, short, k = 8, 256, 16
    settings = RenderSettings(size, size, frames, max_bounces=3, seed=7)
    r = Renderer(scene, settings, PassOptions(max_clamp=0.0, shader_dir=shader_dir),
                 context=context)
    r.frame_seed = U32 - frames // 2
    stats = r.render(frames)
    long_img = r.accumulation().astype(np.float64)
    inv = stats.invalid_samples.as_dict()
    b, inv_b = render_side(scene, RenderSettings(size, size, short, max_bounces=3, seed=0),
                           Side([5000 + i for i in range(k)], [0] * k), context, shader_dir)
    env_px = np.linalg.norm(r.normal(), axis=-1) == 0
    drift = float(np.abs(long_img[env_px] - 1.0).max()) if env_px.any() else float("nan")
    a_stat = float(long_img.mean())
    per_rep = b.mean(axis=(1, 2, 3))
    p = long_run_p_value(a_stat, per_rep, short, frames)
    rel = abs(a_stat - float(per_rep.mean())) / float(per_rep.mean())
    ok = p > alpha and drift <= DRIFT_TOLERANCE
    note = (f"{frames} frames at 8x8 in {stats.seconds:.1f} s ({stats.ms_per_frame:.3f} ms/frame):"
            f" image mean {a_stat:.6f} vs 16 x 256 spp {per_rep.mean():.6f} (rel {rel:.2e}, "
            f"p = {p:.3g}); constant-env pixels drift {drift:.2e} from 1 "
            f"(tolerance {DRIFT_TOLERANCE:g})")
    return CheckResult(case.name, ok, note, p_value=p, invalid=_add(inv, inv_b),
                       details={"frames": frames, "ms_per_frame": stats.ms_per_frame,
                                "drift": drift, "rel_difference": rel})


# A constant sample c averaged by mix(old, c, 1/(n+1)) = old + (c - old) / (n + 1) stays c up to
# one rounding of the product per step, and an error introduced at step n is scaled by n / N by
# the later steps: the bound below is 16 ulps of 1, far above that and far below any drift a
# wrong running average makes (a 1 / (n + 2) weight would leave 1 - 1e-5 after 10^5 frames).
DRIFT_TOLERANCE = 16 * 2.0**-23


# -- an 8k x 4k map --------------------------------------------------------------------------------


def env_8k(case: StressCase, work: Path, alpha: float, context: Any,
           shader_dir: Path | None = None) -> CheckResult:
    """An 8192 x 4096 map (2^25 texels, more than a float's 24 bits can index) against a 64 x 32
    map of the same smooth function, each texel holding the function at its lookup point: equal
    expectations up to bilinear interpolation (relative error <= 1e-3 at 64 x 32, below the
    test's detectable bias), A/B at 16x16. Vulkan-only because Mitsuba's reference at 8k x 4k
    costs minutes and gigabytes on 2 cores for no different question."""
    scene_small = _trio_scene(work, case.name, smooth_env(64, 32))
    scene_big, _ = load_scene(work / case.name / f"{case.name}.json")
    scene_big.env = EnvMap(smooth_env(8192, 4096), None, 1.0, 0.0)
    spp, k = 16, 16
    settings = RenderSettings(16, 16, spp, max_bounces=2, seed=0)
    a, inv_a = render_side(scene_big, settings,
                           Side([100 + i for i in range(k)], [0] * k), context, shader_dir)
    b, inv_b = render_side(scene_small, settings,
                           Side([200 + i for i in range(k)], [0] * k), context, shader_dir)
    p, mdb, ok = ab_test(a, b, alpha)
    note = f"8192x4096 vs 64x32 map of one function: A/B p = {p:.3g}, detectable {100 * mdb:.2f} %"
    return CheckResult(case.name, ok, note, p_value=p, mdb=mdb, invalid=_add(inv_a, inv_b))


def smooth_env(width: int, height: int) -> np.ndarray:
    """(1 + 0.5 y + 0.3 x) x a warm colour at each texel's lookup direction: smooth, positive."""
    d = pg.env_directions(width, height)
    f = 1.0 + 0.5 * d[..., 1] + 0.3 * d[..., 0]
    return (f[..., None] * np.array([1.0, 0.8, 0.6])).astype(np.float32)


# -- shading normals -------------------------------------------------------------------------------


def finite_normals(case: StressCase, work: Path, alpha: float, context: Any,
                   shader_dir: Path | None = None) -> CheckResult:
    """The first-hit shading normal (the pass's normal AOV) is finite at every pixel of the
    case's own scene (written by the agreement judge). A NaN shading normal fails every
    direction test, so the surface renders black without a single NaN sample: the counters
    cannot see it, the AOV can."""
    from vulkan_pt.renderer import PassOptions, Renderer

    path = work / case.name / f"{case.name}.json"
    scene, manifest = load_scene(path)
    v = manifest.validate
    r = Renderer(scene, RenderSettings(v.width, v.height, 4, max_bounces=1, seed=0),
                 PassOptions(max_clamp=0.0, shader_dir=shader_dir),
                 context=context)
    r.render(4)
    bad = int(np.count_nonzero(~np.isfinite(r.normal()).all(axis=-1)))
    return CheckResult(case.name, bad == 0, f"{bad} pixel(s) with a non-finite shading normal")


# -- the loader's refusals -------------------------------------------------------------------------


def tiny_env(case: StressCase, work: Path, alpha: float, context: Any,
             shader_dir: Path | None = None) -> CheckResult:
    """1x1 and 1x2 maps: the loader refuses maps below 2x2 with one line (docs/design.md,
    Hostile input): align-corners in v needs two rows. The check is that the refusal is an
    InputError naming the file and the size, not a crash or a silent constant."""
    notes, ok = [], True
    for w, h in ((1, 1), (1, 2), (2, 1)):
        name = f"{case.name}_{w}x{h}"
        spec = spheres(name, rough_trio()[:1], env_sun(w, h, 1, 1.0), "tiny env")
        write_scene(spec, work / name)
        try:
            load_scene(work / name / f"{name}.json")
            notes.append(f"{w}x{h} accepted")
            ok = False
        except InputError as e:
            msg = str(e)
            good = "too small" in msg and "\n" not in msg
            ok &= good
            notes.append(f"{w}x{h} refused: '{msg.split(': ')[-1]}'")
    return CheckResult(case.name, ok, "; ".join(notes))
