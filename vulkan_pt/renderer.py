"""The Python API of the Vulkan pass: load a scene, set settings, render N samples, read back
the accumulation / albedo / normal as float32 arrays, plus statistics."""

from __future__ import annotations

import hashlib
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from tqdm import tqdm

from engines.replicates import InvalidSamples
from scenes.model import Camera, Scene
from scenes.settings import RenderSettings
from vpt_common.cache import cache_root
from vulkan_pt import gpu_scene
from vulkan_pt.camera import camera_matrices
from vulkan_pt.errors import DeviceError
from vulkan_pt.sampler import blue_noise_offsets_u32, blue_noise_texture, sobol_direction_numbers
from vulkan_pt.shader_compiler import ShaderSet, compile_shader_set

SAMPLERS = ("sobol", "pcg")
TECHNIQUES = ("mis", "nee", "bsdf")
PRIMITIVE_ORDERS = ("median", "morton")


@dataclass(frozen=True)
class PassOptions:
    """Vulkan-side options that the Mitsuba side does not share."""

    max_clamp: float = 10.0  # firefly clamp; 0 disables (validation always disables it)
    sampler: str = "sobol"
    device: str = "lavapipe"
    shader_dir: Path | None = None
    validation: bool = False  # VK_LAYER_KHRONOS_validation with an error-counting messenger
    accumulate: bool = True  # False: per-frame mode (each frame stores only its own sample)
    # How the environment is reached: "mis" (light + BRDF sampling, the power heuristic),
    # "nee" (light sampling alone), "bsdf" (BRDF sampling alone). All three are unbiased:
    # the technique decomposition compares each with Mitsuba and with the others.
    technique: str = "mis"
    # How triangles and instances are submitted to the BVH builder, which on lavapipe makes a
    # balanced tree in submission order: "median" (recursive median cuts along the longest axis,
    # the tree that builder can make best) or "morton" (the Morton curve). Images are the same
    # either way (tests/vulkan_pt/test_morton_order.py); only traversal speed differs.
    primitive_order: str = "median"
    # Write the aux albedo / normal images (OIDN's guides, the EXR's extra layers); off, the
    # raygen skips their loads and stores (WRITE_AUX). Radiance is the same either way.
    aux: bool = True
    # Frames one ray-generation launch renders, 1.._core.MAX_SAMPLES_PER_LAUNCH; None: the
    # device's default (_core.default_samples_per_launch: 1 on lavapipe, on a GPU enough that a
    # launch traces >= 2^20 paths). Images are bit-identical for any value; alpha scenes keep 1.
    samples_per_launch: int | None = None


@dataclass
class RenderStats:
    frames: int = 0
    rays: int = 0
    paths: int = 0
    nan_samples: int = 0
    inf_samples: int = 0
    negative_samples: int = 0
    seconds: float = 0.0

    def add(self, d: dict) -> None:
        for k in ("frames", "rays", "paths", "nan_samples", "inf_samples", "negative_samples"):
            setattr(self, k, getattr(self, k) + int(d[k]))
        self.seconds += float(d["seconds"])

    @property
    def invalid_samples(self) -> InvalidSamples:
        return InvalidSamples(self.nan_samples, self.inf_samples, self.negative_samples)

    @property
    def ms_per_frame(self) -> float:
        return 1e3 * self.seconds / self.frames if self.frames else 0.0

    @property
    def rays_per_second(self) -> float:
        return self.rays / self.seconds if self.seconds > 0 else 0.0

    @property
    def paths_per_second(self) -> float:
        return self.paths / self.seconds if self.seconds > 0 else 0.0

    def to_json(self) -> dict:
        d = asdict(self)
        d.update(
            ms_per_frame=self.ms_per_frame,
            rays_per_second=self.rays_per_second,
            paths_per_second=self.paths_per_second,
        )
        return d


def _core():
    from vulkan_pt import _core  # the compiled host; imported only when rendering

    return _core


def pipeline_cache_file(context) -> Path:
    """The VkPipelineCache file of this device and driver, beside the SPIR-V cache (the driver
    also checks the data's header itself and ignores another driver's)."""
    key = hashlib.sha256(f"{context.device_name}|{context.driver_name}".encode()).hexdigest()
    return cache_root() / "pipelines" / f"{key[:24]}.bin"


def open_context(device: str = "lavapipe", validation: bool = False,
                 pipeline_cache: bool = True):
    """A Vulkan context, or DeviceError (CLI exit code 3) when no usable device is there.
    ``pipeline_cache``: create pipelines through the on-disk VkPipelineCache (lavapipe then skips
    most of the pipeline's compilation in a later process); a cache folder that cannot be
    written only costs that time."""
    try:
        ctx = _core().Context(device, validation)
    except (RuntimeError, ValueError) as e:  # no device, no ray tracing, no validation layer
        raise DeviceError(f"cannot open Vulkan device '{device}': {e}") from e
    if pipeline_cache:
        path = pipeline_cache_file(ctx)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError:
            return ctx
        ctx.use_pipeline_cache(str(path))
    return ctx


def check_samples_per_launch(k: int | None, maximum: int) -> None:
    """ValueError unless ``k`` is None (the device's default) or an int in 1..maximum."""
    if k is None:
        return
    if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= maximum:
        raise ValueError(f"samples_per_launch must be an int within 1..{maximum} or None, "
                         f"got {k!r}")


@dataclass
class Renderer:
    scene: Scene
    settings: RenderSettings
    options: PassOptions = field(default_factory=PassOptions)
    context: object | None = None  # a shared _core.Context (one device for several renderers)

    def __post_init__(self) -> None:
        if self.options.sampler not in SAMPLERS:
            raise ValueError(f"sampler must be one of {SAMPLERS}")
        if self.options.technique not in TECHNIQUES:
            raise ValueError(f"technique must be one of {TECHNIQUES}")
        if self.options.primitive_order not in PRIMITIVE_ORDERS:
            raise ValueError(f"primitive_order must be one of {PRIMITIVE_ORDERS}")
        if self.scene.camera is None:
            raise ValueError("the scene has no camera")
        core = _core()
        check_samples_per_launch(self.options.samples_per_launch, core.MAX_SAMPLES_PER_LAUNCH)
        if self.context is None:
            self.context = open_context(self.options.device, self.options.validation)
        t0 = time.perf_counter()
        self.shaders: ShaderSet = compile_shader_set(self.options.shader_dir)
        self.shader_seconds = time.perf_counter() - t0
        t0 = time.perf_counter()
        self.device_scene = self._upload_scene(core)
        self.upload_seconds = time.perf_counter() - t0
        s = self.shaders
        sobol = np.ascontiguousarray(sobol_direction_numbers().reshape(-1), dtype=np.uint32)
        noise = blue_noise_offsets_u32(blue_noise_texture()).reshape(-1).astype(np.uint32)
        stages = (s.raygen, s.miss, s.shadow_miss, s.closest_hit, s.any_hit)
        self._pass = core.ReferenceViewPass(self.device_scene, *stages, sobol, noise)
        self.apply_settings(self.settings)
        self.set_camera(self.scene.camera)
        self.total = RenderStats()

    # ---- scene upload ---------------------------------------------------------------------
    def _upload_scene(self, core: ModuleType) -> Any:
        """The scene's GPU resources (a _core.GpuScene), built; the pass only binds them."""
        scene = self.scene
        order = (core.PrimitiveOrder.MORTON if self.options.primitive_order == "morton"
                 else core.PrimitiveOrder.MEDIAN_SPLIT)
        g = core.GpuScene(self.context, order)
        for mesh in scene.meshes:
            g.add_mesh(
                gpu_scene.pack_vertices(mesh),
                np.ascontiguousarray(mesh.indices, dtype=np.uint32),
                mesh.material,
                gpu_scene.mesh_is_opaque(scene, mesh),
            )
        for inst in scene.instances:
            g.add_instance(inst.mesh, gpu_scene.instance_matrix_3x4(inst.to_world))
        g.set_materials(gpu_scene.pack_materials(scene.materials))
        for tex in scene.textures:
            gpu_scene.upload_texture(g, tex)
        if scene.env is not None:
            # The alias table is built from these weights in C++ and stays there; an all-zero
            # map leaves env NEE off.
            rgb = np.ascontiguousarray(scene.env.pixels, dtype=np.float32)
            g.set_environment(rgb, gpu_scene.env_sampling_weights(scene.env))
        g.build()
        return g

    @property
    def env_weight_total(self) -> float:
        """Sum of the env map's sampling weights (0: no env NEE possible)."""
        return float(self.device_scene.env_weight_total)

    # ---- per-frame inputs (changes reset the accumulation) -------------------------------
    def set_camera(self, camera: Camera) -> None:
        c2w, inv_proj = camera_matrices(camera, self.settings.width, self.settings.height)
        self._pass.set_camera(c2w, inv_proj, float(camera.znear))

    def set_environment_transform(self, rotation_deg: float, scale: float) -> None:
        self._pass.set_environment_transform(rotation_deg, scale)

    def apply_settings(self, settings: RenderSettings, options: PassOptions | None = None) -> None:
        settings.validate()
        self.settings = settings
        if options is not None:
            self.options = options
        core = _core()
        ps = core.PassSettings()
        ps.width, ps.height = settings.width, settings.height
        ps.max_bounces = settings.max_bounces
        ps.max_clamp = float(self.options.max_clamp)
        ps.env_sampling = settings.env_sampling and self.options.technique != "bsdf"
        ps.nee_only = self.options.technique == "nee"
        self.directional_lights = settings.directional_on(self.scene)  # not the technique's
        ps.directional_lights = self.directional_lights
        ps.sampler = (
            core.SamplerKind.PCG if self.options.sampler == "pcg" else core.SamplerKind.SOBOL
        )
        ps.seed = settings.seed
        ps.accumulate = self.options.accumulate
        ps.aux = self.options.aux
        self._pass.settings = ps
        check_samples_per_launch(self.options.samples_per_launch, core.MAX_SAMPLES_PER_LAUNCH)
        self._pass.samples_per_launch = self.options.samples_per_launch
        lights = gpu_scene.pack_lights(self.scene) if self.directional_lights else np.zeros(0)
        self._pass.set_lights(np.ascontiguousarray(lights, dtype=np.float32))
        env = self.scene.env
        if env is not None:
            self._pass.set_environment_transform(env.rotation_y_deg, env.scale)
        if self.scene.camera is not None:
            self.set_camera(self.scene.camera)

    # ---- rendering --------------------------------------------------------------------------
    def render(
        self, spp: int, progress: bool = False, batch_seconds: float = 0.5, on_batch=None
    ) -> RenderStats:
        """Renders `spp` more frames of one sample per pixel; batches frames per submission."""
        stats = RenderStats()
        batch = 1
        with tqdm(total=spp, unit="spp", disable=not progress, leave=False) as bar:
            while stats.frames < spp:
                n = min(batch, spp - stats.frames)
                d = self._pass.render(n)
                stats.add(d)
                bar.update(n)
                per_frame = d["seconds"] / max(n, 1)
                batch = max(1, min(256, int(batch_seconds / max(per_frame, 1e-6))))
                if on_batch is not None:
                    on_batch(self.sample_count)
        self.total.add(asdict(stats))
        return stats

    def reset(self) -> None:
        self._pass.reset()

    @property
    def sample_count(self) -> int:
        return self._pass.sample_count

    @property
    def frame_seed(self) -> int:
        """The uint32 the next frame's samples are seeded from; it advances by one per frame
        (wrapping at 2^32) and reset() leaves it alone. Setting it places a run anywhere on that
        sequence, e.g. across the wrap."""
        return int(self._pass.frame_seed)

    @frame_seed.setter
    def frame_seed(self, value: int) -> None:
        if not 0 <= value < 1 << 32:
            raise ValueError(f"frame_seed {value} is not a uint32")
        self._pass.frame_seed = int(value)

    @property
    def samples_per_launch(self) -> int:
        """Frames per ray-generation launch that render() uses (the option resolved)."""
        return int(self._pass.effective_samples_per_launch)

    @property
    def pipeline_seconds(self) -> float:
        """Ray-tracing pipeline creation, summed over the specialisation variants built so far."""
        return float(self._pass.pipeline_seconds)

    @property
    def raw(self):
        """The underlying _core.ReferenceViewPass (tests poke at sample/frame counters)."""
        return self._pass

    def accumulation(self) -> np.ndarray:
        """Running mean, (H, W, 3) float32 linear radiance."""
        return self._pass.read_accumulation()[..., :3].copy()

    def invalid_sample_counts(self) -> np.ndarray:
        """Per-pixel count of NaN / Inf samples since the last reset (they contribute zero)."""
        return self._pass.read_accumulation()[..., 3].copy()

    def albedo(self) -> np.ndarray:
        return self._pass.read_albedo()[..., :3].copy()

    def normal(self) -> np.ndarray:
        return self._pass.read_normal()[..., :3].copy()

    def upload_denoised(self, rgb: np.ndarray) -> None:
        rgba = np.ones((*rgb.shape[:2], 4), dtype=np.float32)
        rgba[..., :3] = rgb
        self._pass.upload_denoised(rgba)

    def denoised(self) -> np.ndarray:
        return self._pass.read_denoised()[..., :3].copy()

    # ---- introspection ------------------------------------------------------------------------
    def pipeline_info(self) -> dict:
        p = self._pass
        return {
            "stages": p.stages(),
            "sbt_regions": {
                k: {"offset": v[0], "stride": v[1], "size": v[2]}
                for k, v in p.sbt_regions().items()
            },
            "recursion_depth": p.recursion_depth,
            "device_max_recursion_depth": self.context.max_recursion_depth,
            "features": {k: bool(v) for k, v in p.features().items()},
            "samples_per_launch": self.samples_per_launch,
            "shader_dir": str(self.shaders.directory),
        }

    def device_info(self) -> dict:
        return {
            "device": self.context.device_name,
            "driver": self.context.driver_name,
            "is_cpu": self.context.is_cpu,
        }
