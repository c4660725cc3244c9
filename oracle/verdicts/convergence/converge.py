"""`vpt converge`'s verdict code: per scene, error against run time and sample count for the Vulkan
pass (raw and OIDN-denoised, Sobol and PCG) and Mitsuba, each at doubling sample counts with
independent replicates, against a high-sample Mitsuba reference; equal-time images; the firefly
clamp's bias against its threshold. Everything in linear radiance
(oracle.verdicts.convergence.error_curves).

Time is the wall clock of the sampling itself (the median over a level's replicates, so that a
first replicate paying for a kernel compilation does not count); one-time costs (shader
compilation, scene upload with BLAS/TLAS build, pipeline creation, Mitsuba's scene load and JIT,
OIDN's first call) are measured apart and reported beside it.

Replicates per level: at least ``replicates``, and at least ``level_samples`` samples per pixel
over the level's replicates (``replicates_at``): a low-spp replicate's error is heavy-tailed (a
firefly in one replicate moves its relMSE tenfold), so the cheap levels get many replicates and
every level sees about the same number of samples; the error bars, one standard error over a
level's replicates, then mean about the same at every level.

The reference's own noise, relMSE_ref = mean_p V_R / (R^2 + eps), is subtracted from every
point and recorded beside the curves (``reference.relmse``) so that a page can show it under
them; a reference is good enough when it is well below the smallest error plotted.

Seeds: the curve of index c, level i renders with master seed ``CURVE_SEED + 64 c + i`` (each
renderer's replicate stride then gives disjoint replicate seeds while a level has fewer
replicates than the Vulkan stride, MAX_REPLICATES), the reference with ``REFERENCE_SEED``: no
replicate of any curve shares a seed with the reference or with `vpt validate` (master 1).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from engines.replicates import SEED_STRIDES, ReplicateResult
from oracle.verdicts.convergence.error_curves import (
    REL_EPS,
    ClampPoint,
    CurvePoint,
    clamp_point,
    curve_point,
    fit_slope,
)
from scenes import load_scene
from scenes.errors import InputError
from scenes.model import Scene
from scenes.settings import RenderSettings, resolve_settings

CURVE_SEED = 1 << 20
REFERENCE_SEED = 1 << 21
CURVES = ("vulkan", "vulkan_denoised", "mitsuba", "vulkan_pcg")
MAX_EQUAL_TIME_SPP = 1 << 14
MAX_REPLICATES = SEED_STRIDES["vulkan"]  # more would reuse the next level's seeds


@dataclass(frozen=True)
class ConvergeConfig:
    """What one scene's measurement renders. ``size`` None: the manifest's validate size."""

    levels: tuple[int, ...] = (1, 2, 4, 8, 16, 32, 64, 128, 256)
    replicates: int = 16  # the fewest of any level (and the clamp's)
    level_samples: int = 256  # samples per pixel a level spends at least, over its replicates
    reference_spp: int = 1024
    reference_replicates: int = 8
    size: tuple[int, int] | None = (96, 96)
    clamp_thresholds: tuple[float, ...] = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
    clamp_spp: int = 64
    equal_time_levels: tuple[int, ...] = (2, 4, 6)  # indices into levels: the budgets
    use_cache: bool = True
    cache_dir: Path | None = None
    shader_dir: Path | None = None
    device: str = "lavapipe"

    def __post_init__(self) -> None:
        if not 2 <= self.replicates <= self.replicates_at(1) <= MAX_REPLICATES:
            raise ValueError(f"replicates per level must be in [2, {MAX_REPLICATES}]")

    def replicates_at(self, spp: int) -> int:
        """A level's replicates: at least ``replicates``, and ``level_samples`` spp in all."""
        return max(self.replicates, -(-self.level_samples // spp))

    @classmethod
    def quick(cls, **kw: Any) -> ConvergeConfig:
        """The main job's size (`make run`, `vpt report --quick`): the manifest's validate
        image size, spp 1..32 with 64 down to 16 replicates per level, a reference of 4096 spp
        (128x the top level's)."""
        return cls(levels=(1, 2, 4, 8, 16, 32), replicates=16, level_samples=64,
                   reference_spp=256, reference_replicates=16, size=None,
                   clamp_thresholds=(0.5, 2.0, 8.0, 32.0), clamp_spp=8,
                   equal_time_levels=(1, 3, 5), **kw)

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        for k in ("cache_dir", "shader_dir"):
            d[k] = None if d[k] is None else str(d[k])
        return d


@dataclass
class Curve:
    name: str
    points: list[CurvePoint] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        xs_t = [p.seconds for p in self.points]
        xs_n = [p.spp for p in self.points]
        out: dict[str, Any] = {"name": self.name, "points": [p.to_json() for p in self.points]}
        for metric in ("relmse", "mse"):
            for axis, xs in (("time", xs_t), ("spp", xs_n)):
                fit = fit_slope(xs, [getattr(p, metric) for p in self.points])
                out[f"fit_{metric}_{axis}"] = fit.to_json() if fit else None
        top = self.points[-1]  # the tightest estimate of the floor: the smallest variance
        out["bias_floor"] = {"spp": top.spp, "rel_bias2": top.rel_bias2,
                             "rel_bias2_ci": list(top.rel_bias2_ci), "bias2": top.bias2,
                             "bias2_ci": list(top.bias2_ci)}
        out["efficiency"] = top.efficiency
        return out


@dataclass
class SceneConvergence:
    name: str
    manifest: Path
    settings: dict[str, Any]
    reference: dict[str, Any]
    one_time: dict[str, dict[str, float]]
    curves: dict[str, Curve]
    equal_time: list[dict[str, Any]]
    clamp: list[ClampPoint]
    files: list[str]
    seconds: float

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "manifest": str(self.manifest), "settings": self.settings,
                "reference": self.reference, "one_time": self.one_time,
                "curves": {k: c.to_json() for k, c in self.curves.items()},
                "equal_time": self.equal_time, "clamp": [c.to_json() for c in self.clamp],
                "files": self.files, "seconds": self.seconds}


def scene_settings(path: Path, config: ConvergeConfig) -> tuple[str, Scene, RenderSettings]:
    """The curves' settings: ``config.size``, else the validate budget's image size (the
    curves and the verdict at one size), else the scene's own (scenes.settings.resolve_settings)."""
    scene, manifest = load_scene(path)
    width = height = None
    if config.size is not None:
        width, height = config.size
    elif manifest is not None and manifest.validate is not None:
        width, height = manifest.validate.width, manifest.validate.height
    if scene.camera is None:
        raise InputError(path, "the scene has no camera")
    settings = resolve_settings(manifest, width=width, height=height, spp=config.levels[0],
                                seed=CURVE_SEED, subject=path)
    return (manifest.name if manifest else Path(path).stem), scene, settings


class _Sides:
    """Both renderers at one scene's settings, with the one-time costs measured once."""

    def __init__(self, scene: Scene, settings: RenderSettings, config: ConvergeConfig,
                 context: Any) -> None:
        self.scene, self.settings, self.config, self.context = scene, settings, config, context
        self.one_time: dict[str, dict[str, float]] = {}

    def pass_options(self, sampler: str = "sobol", max_clamp: float = 0.0):
        from vulkan_pt.renderer import PassOptions

        return PassOptions(max_clamp=max_clamp, sampler=sampler, device=self.config.device,
                           shader_dir=self.config.shader_dir)

    def features(self, spp: int) -> tuple[np.ndarray, np.ndarray]:
        """Albedo and normal for OIDN (from their own render, at the top level's spp), and the
        Vulkan side's one-time costs: the first Renderer of the process pays for them."""
        from vulkan_pt.renderer import Renderer

        t0 = time.perf_counter()
        r = Renderer(self.scene, replace(self.settings, spp=spp, seed=REFERENCE_SEED + 1),
                     self.pass_options(), context=self.context)
        built = time.perf_counter() - t0
        t0 = time.perf_counter()
        r.render(1)
        first = time.perf_counter() - t0
        steady = r.render(1).seconds
        r.render(max(0, spp - 2))
        self.one_time["vulkan"] = {
            "shader_compile_s": r.shader_seconds,
            "scene_upload_blas_tlas_s": r.upload_seconds,
            "pipeline_and_sbt_s": max(0.0, built - r.shader_seconds - r.upload_seconds),
            "first_frame_overhead_s": max(0.0, first - steady),
        }
        self.device = r.device_info()
        return r.albedo(), r.normal()

    def vulkan(self, spp: int, seed: int, replicates: int, sampler: str = "sobol",
               max_clamp: float = 0.0) -> ReplicateResult:
        from vulkan_pt.replicates import render_replicates

        return render_replicates(self.scene, replace(self.settings, spp=spp, seed=seed),
                                 replicates, self.pass_options(sampler, max_clamp),
                                 context=self.context, keep_images=True)

    def mitsuba(self, spp: int, seed: int, replicates: int) -> ReplicateResult:
        from reference.ground_truth import render_reference

        return render_reference(self.scene, replace(self.settings, spp=spp, seed=seed),
                                replicates,
                                cache_dir=self.config.cache_dir, use_cache=self.config.use_cache)

    def mitsuba_one_time(self) -> None:
        """Scene export + load and the first render's JIT, measured on a throwaway render."""
        import mitsuba as mi

        from reference.exporter import export_dict
        from reference.mitsuba_env import init_mitsuba

        variant = init_mitsuba()
        t0 = time.perf_counter()
        mi_scene = mi.load_dict(export_dict(self.scene, self.settings))
        loaded = time.perf_counter() - t0
        times = []
        for seed in (0, 1):
            t0 = time.perf_counter()
            np.asarray(mi.render(mi_scene, seed=seed, spp=1))
            times.append(time.perf_counter() - t0)
        self.one_time["mitsuba"] = {"export_and_load_s": loaded,
                                    "jit_first_render_s": max(0.0, times[0] - times[1])}
        self.variant = variant


def _denoise_all(images: np.ndarray, albedo: np.ndarray,
                 normal: np.ndarray) -> tuple[np.ndarray, list[float]]:
    from vulkan_pt.denoise import denoise

    out, seconds = [], []
    for img in images:
        t0 = time.perf_counter()
        out.append(denoise(img, albedo, normal))
        seconds.append(time.perf_counter() - t0)
    return np.stack(out), seconds


def converge_scene(path: Path, config: ConvergeConfig, out_dir: Path, context: Any,
                   progress: Callable[[str], None] | None = None) -> SceneConvergence:
    """Render one scene's convergence data; equal-time images and the reference go to
    ``out_dir`` as EXR (linear radiance)."""
    from oracle.executor.provenance import exr_attributes
    from oracle.imageio import write_exr

    say = progress or (lambda _m: None)
    start = time.perf_counter()
    name, scene, settings = scene_settings(path, config)
    sides = _Sides(scene, settings, config, context)
    files: list[str] = []

    def save(tag: str, image: np.ndarray, **header: str) -> str:
        file = f"{name}_{tag}.exr"
        write_exr(out_dir / file, np.asarray(image, dtype=np.float32),
                  header=exr_attributes(kind=f"converge-{tag}", scene=name, **header))
        files.append(file)
        return file

    say(f"{name}: reference {config.reference_replicates} x {config.reference_spp} spp")
    ref = sides.mitsuba(config.reference_spp, REFERENCE_SEED, config.reference_replicates)
    ref_var = ref.variance_of_mean
    ref_weights = 1.0 / (ref.mean * ref.mean + REL_EPS)
    ref_noise = {"relmse": float((ref_var * ref_weights).mean()), "mse": float(ref_var.mean())}
    ref_file = save("reference", ref.mean, spp=str(config.reference_spp * ref.replicates))
    albedo, normal = sides.features(config.levels[-1])
    sides.mitsuba_one_time()
    t0 = time.perf_counter()
    _denoise_all(np.zeros((1, *ref.mean.shape)), albedo, normal)
    sides.one_time["oidn"] = {"first_call_s": time.perf_counter() - t0}

    curves = {c: Curve(c) for c in CURVES}
    level_images: dict[int, tuple[ReplicateResult, np.ndarray, list[float]]] = {}
    for i, spp in enumerate(config.levels):
        k = config.replicates_at(spp)
        say(f"{name}: {spp} spp x {k} replicates, Vulkan (Sobol, PCG, denoised) and Mitsuba")
        vk = sides.vulkan(spp, CURVE_SEED + i, k)
        curves["vulkan"].points.append(curve_point(vk.images, vk.seconds, ref.mean, ref_var, spp))
        den, den_s = _denoise_all(vk.images, albedo, normal)
        den_total = [a + b for a, b in zip(vk.seconds, den_s, strict=True)]
        curves["vulkan_denoised"].points.append(
            curve_point(den, den_total, ref.mean, ref_var, spp))
        level_images[i] = (vk, den, den_total)
        pcg = sides.vulkan(spp, CURVE_SEED + 64 + i, k, sampler="pcg")
        curves["vulkan_pcg"].points.append(
            curve_point(pcg.images, pcg.seconds, ref.mean, ref_var, spp))
        mi_r = sides.mitsuba(spp, CURVE_SEED + 128 + i, k)
        curves["mitsuba"].points.append(
            curve_point(mi_r.images, mi_r.seconds, ref.mean, ref_var, spp))

    # Equal time: Mitsuba's spp from its measured seconds per sample at the top level.
    top = curves["mitsuba"].points[-1]
    mi_per_spp = top.seconds / top.spp
    equal_time = []
    for j, li in enumerate(config.equal_time_levels):
        if li >= len(config.levels):
            continue
        vk, den, den_total = level_images[li]
        budget = float(np.median(vk.seconds))
        spp_m = int(min(MAX_EQUAL_TIME_SPP, max(1, round(budget / max(mi_per_spp, 1e-9)))))
        say(f"{name}: equal time {budget:.3f} s: Vulkan {config.levels[li]} spp, "
            f"Mitsuba {spp_m} spp")
        m = sides.mitsuba(spp_m, CURVE_SEED + 192 + j, replicates=2)
        equal_time.append({
            "budget_s": budget,
            "vulkan": {"spp": config.levels[li], "seconds": float(vk.seconds[0]),
                       "file": save(f"equal{j}_vulkan", vk.images[0])},
            "vulkan_denoised": {"spp": config.levels[li], "seconds": float(den_total[0]),
                                "file": save(f"equal{j}_vulkan_denoised", den[0])},
            "mitsuba": {"spp": spp_m, "seconds": float(m.seconds[0]),
                        "file": save(f"equal{j}_mitsuba", m.images[0])},
            "reference": ref_file,
        })

    say(f"{name}: firefly clamp at {', '.join(f'{t:g}' for t in config.clamp_thresholds)}")
    clamp = []
    for j, threshold in enumerate((0.0, *config.clamp_thresholds)):
        r = sides.vulkan(config.clamp_spp, CURVE_SEED + 256 + j, config.replicates,
                         max_clamp=threshold)
        clamp.append(clamp_point(threshold, r.images, r.seconds, ref.mean, ref_var,
                                 config.clamp_spp))

    return SceneConvergence(
        name=name, manifest=Path(path),
        settings={"render": settings.to_json(), "device": getattr(sides, "device", {}),
                  "mitsuba_variant": getattr(sides, "variant", None),
                  "seeds": {"curve_base": CURVE_SEED, "reference": REFERENCE_SEED}},
        reference={"spp": config.reference_spp, "replicates": ref.replicates,
                   "seconds": float(sum(ref.seconds)), "file": ref_file,
                   "cache_hit": bool(ref.info.get("cache_hit")), **ref_noise},
        one_time=sides.one_time, curves=curves, equal_time=equal_time, clamp=clamp,
        files=files, seconds=time.perf_counter() - start,
    )
