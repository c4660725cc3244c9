"""Python API over the compute kernels in ``vulkan_pt/harness/glsl/``: the path tracer's GLSL (BRDF
lobes, environment alias table, random numbers, MIS) evaluated on numpy arrays on lavapipe.

Staging. The kernels ``#include "include/brdf.glsl"`` etc. relative to themselves: the same
include functions the ray-tracing stages call (``shading_mis`` calls the closest-hit's
``env_nee`` and ``brdf_continuation`` and the miss shader's ``env_miss_radiance``), with shims
for what a stage would supply. For a shader directory D (default ``vulkan_pt/shaders``; tests
pass mutated copies) the harness makes a staging directory (under the cache root, one per
D) holding copies of the kernel files and a symlink ``include -> D/include``, so glslang compiles
D's very files, not copies of them. SPIR-V is cached by content
(:func:`vulkan_pt.shader_compiler.compile_glsl`), so restaging costs nothing. The cache root is a
parameter (``cache``; None: the user's, vpt_common.cache): a caller compiling throwaway copies
(the defect catalogue's mutants) passes a scratch folder, so none of them stays in the user's
cache.

Arrays: every argument broadcasts against the others (numpy rules); results are float32 /
uint32 arrays of the broadcast length. Directions are in the BRDF's local frame (normal +Z)
for :class:`BrdfKernels` and in world space for :class:`EnvKernels`.
"""

from __future__ import annotations

import hashlib
import math
import shutil
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from vpt_common.atomic_write import atomic_file
from vpt_common.cache import cache_root
from vulkan_pt.shader_compiler import (
    DEFAULT_SHADER_DIR,
    check_shader_dir,
    compile_glsl,
)

KERNEL_DIR = Path(__file__).resolve().parent / "glsl"
LOCAL_SIZE = 64
MAX_GROUPS_X = 32768  # below every device's maxComputeWorkGroupCount[0] (>= 65535)
LOBES = ("combined", "specular", "diffuse")

_staged: set[Path] = set()


def stage_dir(shader_dir: Path | None = None, cache: Path | None = None) -> Path:
    """The staging directory of ``shader_dir``, refreshed once per process. It lives under the
    cache root ``cache`` at a name derived from the shader directory's path, so that the same
    directory stages to the same place (and hits the SPIR-V cache) run after run."""
    src = Path(shader_dir if shader_dir is not None else DEFAULT_SHADER_DIR).resolve()
    check_shader_dir(src)
    key = hashlib.sha256(str(src).encode()).hexdigest()[:16]
    dest = (cache if cache is not None else cache_root()) / "kernel-stage" / key
    if dest not in _staged:
        dest.mkdir(parents=True, exist_ok=True)
        for f in KERNEL_DIR.iterdir():
            if f.suffix in (".comp", ".glsl"):
                shutil.copyfile(f, dest / f.name)
        link = dest / "include"
        if not (link.is_symlink() and link.resolve() == src / "include"):
            # atomic: a concurrent process sees the old or the new link
            with atomic_file(link) as tmp:
                tmp.unlink(missing_ok=True)
                tmp.symlink_to(src / "include", target_is_directory=True)
        _staged.add(dest)
    return dest


def compile_kernel(name: str, shader_dir: Path | None = None, cache: Path | None = None
                   ) -> bytes:
    """SPIR-V of ``kernels/<name>.comp`` against ``shader_dir``'s includes, staged and cached
    under the cache root ``cache`` (None: the user's)."""
    return compile_glsl(stage_dir(shader_dir, cache) / f"{name}.comp", cache=cache)


class Kernel:
    """One compute pipeline: buffers at set 0 bindings 0..k-1, push constants packed by
    ``push_format`` (little-endian struct codes, std430 scalars), 1-D thread index."""

    def __init__(self, ctx: Any, name: str, buffer_count: int, push_format: str,
                 shader_dir: Path | None = None, cache: Path | None = None) -> None:
        from vulkan_pt import _core

        self.push_format = "<" + push_format
        self.kernel = _core.ComputeKernel(
            ctx, compile_kernel(name, shader_dir, cache), buffer_count,
            push_constant_bytes=struct.calcsize(self.push_format),
        )

    def run(self, buffers: list[np.ndarray], n: int, *push: Any) -> None:
        groups = max(1, math.ceil(n / LOCAL_SIZE))
        gx = min(groups, MAX_GROUPS_X)
        gy = math.ceil(groups / gx)
        bufs = [b if b.size else np.zeros(1, dtype=b.dtype) for b in buffers]
        self.kernel.run(bufs, (gx, gy, 1), push_constants=struct.pack(self.push_format, *push))


def _f32(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=np.float32)


def _n(*arrays: Any, trailing: tuple[int, ...] = ()) -> int:
    """Broadcast length of arrays whose last axes are ``trailing`` (0 = scalar per element)."""
    shapes = []
    for a, t in zip(arrays, trailing or (0,) * len(arrays), strict=True):
        s = np.shape(a)
        shapes.append(s[: len(s) - t] if t else s)
    shape = np.broadcast_shapes(*shapes)
    if len(shape) > 1:
        raise ValueError(f"arguments must broadcast to one axis, got {shape}")
    return int(shape[0]) if shape else 1


# ---- BRDF ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BrdfMaterial:
    """glTF inputs of brdf_params: base colour (3,) or (n, 3), metallic and roughness."""

    base_color: Any
    metallic: Any
    roughness: Any

    def fields(self) -> tuple[Any, Any, Any]:
        return (self.base_color, self.metallic, self.roughness)


@dataclass
class BrdfSampleResult:
    wi: np.ndarray  # (n, 3)
    pdf: np.ndarray  # the pdf the sampler returned (combined for "combined")
    weight: np.ndarray  # (n, 3) f cos / pdf ("combined" only; zero for single lobes)
    valid: np.ndarray  # bool
    specular: np.ndarray  # bool: the lobe that produced wi


@dataclass
class BrdfEvalResult:
    f: np.ndarray  # (n, 3)
    pdf: np.ndarray  # combined
    pdf_specular: np.ndarray
    pdf_diffuse: np.ndarray
    p_spec: np.ndarray


class BrdfKernels:
    OPS: ClassVar[dict[str, int]] = {"combined": 0, "specular": 1, "diffuse": 2}
    OP_EVAL = 3

    def __init__(self, ctx: Any, shader_dir: Path | None = None, cache: Path | None = None
                 ) -> None:
        self.kernel = Kernel(ctx, "brdf", 2, "II", shader_dir, cache)

    def _inputs(self, m: BrdfMaterial, wo: Any, x: np.ndarray, n: int) -> np.ndarray:
        inp = np.zeros((n, 12), dtype=np.float32)
        inp[:, 0:3] = np.broadcast_to(_f32(m.base_color), (n, 3))
        inp[:, 3] = np.broadcast_to(_f32(m.metallic), (n,))
        inp[:, 4:7] = np.broadcast_to(_f32(wo), (n, 3))
        inp[:, 7] = np.broadcast_to(_f32(m.roughness), (n,))
        inp[:, 8:12] = x
        return inp

    def sample(self, material: BrdfMaterial, wo: Any, u_lobe: Any, u2: Any,
               lobe: str = "combined") -> BrdfSampleResult:
        n = _n(*material.fields(), wo, u_lobe, u2, trailing=(1, 0, 0, 1, 0, 1))
        x = np.zeros((n, 4), dtype=np.float32)
        x[:, 0] = np.broadcast_to(_f32(u_lobe), (n,))
        x[:, 1:3] = np.broadcast_to(_f32(u2), (n, 2))
        out = np.zeros((n, 8), dtype=np.float32)
        self.kernel.run([self._inputs(material, wo, x, n), out], n, n, self.OPS[lobe])
        flags = out[:, 7].astype(np.int32)
        return BrdfSampleResult(out[:, 0:3], out[:, 3], out[:, 4:7], (flags & 1) != 0,
                                (flags & 2) != 0)

    def eval(self, material: BrdfMaterial, wo: Any, wi: Any) -> BrdfEvalResult:
        n = _n(*material.fields(), wo, wi, trailing=(1, 0, 0, 1, 1))
        x = np.zeros((n, 4), dtype=np.float32)
        x[:, 0:3] = np.broadcast_to(_f32(wi), (n, 3))
        out = np.zeros((n, 8), dtype=np.float32)
        self.kernel.run([self._inputs(material, wo, x, n), out], n, n, self.OP_EVAL)
        return BrdfEvalResult(out[:, 4:7], out[:, 0], out[:, 1], out[:, 2], out[:, 3])

    def pdf(self, material: BrdfMaterial, wo: Any, wi: Any) -> np.ndarray:
        return self.eval(material, wo, wi).pdf

    def pdf_lobe(self, lobe: str, material: BrdfMaterial, wo: Any, wi: Any) -> np.ndarray:
        e = self.eval(material, wo, wi)
        return {"combined": e.pdf, "specular": e.pdf_specular, "diffuse": e.pdf_diffuse}[lobe]

    def specular_probability(self, material: BrdfMaterial, wo: Any) -> np.ndarray:
        return self.eval(material, wo, np.array([0.0, 0.0, 1.0])).p_spec


# ---- environment -----------------------------------------------------------------------------
@dataclass(frozen=True)
class EnvTable:
    """A lat-long map with the renderer's alias table (row 0 = +Y) and its transform."""

    rgb: np.ndarray  # (H, W, 3) float32; empty (0, 0, 3) for sampling-only tables
    width: int
    height: int
    q: np.ndarray  # float32 (H*W,)
    alias: np.ndarray  # uint32
    pmf: np.ndarray  # float32, the stored per-texel probability
    total: float  # sum of the weights (0: env NEE off)
    rotation_deg: float = 0.0
    scale: float = 1.0

    @classmethod
    def from_weights(cls, weights: np.ndarray, rgb: np.ndarray | None = None,
                     rotation_deg: float = 0.0, scale: float = 1.0) -> EnvTable:
        from vulkan_pt import _core

        h, w = weights.shape
        q, alias, pmf, total = _core.build_alias_table(
            np.ascontiguousarray(weights, dtype=np.float64).reshape(-1))
        if rgb is None:
            rgb = np.zeros((0, 0, 3), dtype=np.float32)
        return cls(np.ascontiguousarray(rgb, dtype=np.float32), w, h, q, alias, pmf,
                   float(total), rotation_deg, scale)

    @classmethod
    def from_pixels(cls, pixels: np.ndarray, rotation_deg: float = 0.0,
                    scale: float = 1.0) -> EnvTable:
        """The renderer's weights (gpu_scene.env_sampling_weights) for an (H, W, 3) map."""
        from scenes.model import EnvMap
        from vulkan_pt.gpu_scene import env_sampling_weights

        pixels = np.ascontiguousarray(pixels, dtype=np.float32)
        weights = env_sampling_weights(EnvMap(pixels)).reshape(pixels.shape[:2])
        return cls.from_weights(weights, pixels, rotation_deg, scale)

    def push(self) -> tuple:
        r = math.radians(self.rotation_deg)
        return (self.width, self.height, math.cos(r), math.sin(r), self.scale)


@dataclass
class EnvSampleResult:
    dir: np.ndarray  # (n, 3) world
    pdf: np.ndarray  # solid angle
    texel: np.ndarray  # uint32, row-major


@dataclass
class EnvEvalResult:
    radiance: np.ndarray  # (n, 3)
    pdf: np.ndarray


class EnvKernels:
    OP_SAMPLE, OP_EVALUATE = 0, 1

    def __init__(self, ctx: Any, table: EnvTable, shader_dir: Path | None = None,
                 cache: Path | None = None) -> None:
        self.table = table
        self.kernel = Kernel(ctx, "env", 6, "IIIIfff", shader_dir, cache)
        self._dummy_f = np.zeros(3, dtype=np.float32)
        self._dummy_u = np.zeros(1, dtype=np.uint32)

    def sample(self, r_index: Any, coin: Any, u: Any, v: Any) -> EnvSampleResult:
        n = _n(r_index, coin, u, v)
        inp = np.zeros((n, 4), dtype=np.uint32)
        inp[:, 0] = np.broadcast_to(np.asarray(r_index, dtype=np.uint32), (n,))
        for k, a in enumerate((coin, u, v), start=1):
            inp[:, k] = np.broadcast_to(_f32(a), (n,)).view(np.uint32)
        out = np.zeros((n, 8), dtype=np.float32)
        t = self.table
        # env_eval is not reached by OP_SAMPLE: a dummy radiance buffer saves the upload.
        self.kernel.run([t.q, t.alias, t.pmf, self._dummy_f, inp, out], n, n, self.OP_SAMPLE,
                        *t.push())
        return EnvSampleResult(out[:, :3].copy(), out[:, 3].copy(),
                               out[:, 4].copy().view(np.uint32))

    def evaluate(self, dirs: Any) -> EnvEvalResult:
        n = _n(dirs, trailing=(1,))
        inp = np.zeros((n, 4), dtype=np.uint32)
        inp[:, :3] = np.broadcast_to(_f32(dirs), (n, 3)).view(np.uint32)
        out = np.zeros((n, 8), dtype=np.float32)
        t = self.table
        rgb = t.rgb.reshape(-1) if t.rgb.size else self._dummy_f
        self.kernel.run([self._dummy_f, self._dummy_u, t.pmf, rgb, inp, out], n, n,
                        self.OP_EVALUATE, *t.push())
        return EnvEvalResult(out[:, :3].copy(), out[:, 3].copy())

    def pdf(self, dirs: Any) -> np.ndarray:
        return self.evaluate(dirs).pdf

    def eval(self, dirs: Any) -> np.ndarray:
        return self.evaluate(dirs).radiance


# ---- random numbers --------------------------------------------------------------------------
class RandomKernels:
    OP_RAND, OP_SOBOL, OP_UNIT_FLOAT = 0, 1, 2

    def __init__(self, ctx: Any, shader_dir: Path | None = None,
                 sobol_v: np.ndarray | None = None, blue_noise: np.ndarray | None = None,
                 cache: Path | None = None) -> None:
        from vulkan_pt.sampler import (
            blue_noise_offsets_u32,
            blue_noise_texture,
            sobol_direction_numbers,
        )

        if sobol_v is None:
            sobol_v = sobol_direction_numbers()
        if blue_noise is None:
            blue_noise = blue_noise_offsets_u32(blue_noise_texture())
        self.sobol_v = np.ascontiguousarray(sobol_v, dtype=np.uint32).reshape(-1)
        self.blue_noise = np.ascontiguousarray(blue_noise, dtype=np.uint32).reshape(-1)
        self.kernel = Kernel(ctx, "random", 4, "II", shader_dir, cache)

    def _run(self, op: int, dims: Any, sample_index: Any = 0, pixel: Any = (0, 0),
             frame_seed: Any = 0, seed_key: Any = 0, use_pcg: Any = False) -> np.ndarray:
        n = _n(dims, sample_index, pixel, frame_seed, seed_key, use_pcg,
               trailing=(0, 0, 1, 0, 0, 0))
        inp = np.zeros((n, 8), dtype=np.uint32)
        for k, a in enumerate((dims, sample_index)):
            inp[:, k] = np.broadcast_to(np.asarray(a, dtype=np.uint32), (n,))
        inp[:, 2:4] = np.broadcast_to(np.asarray(pixel, dtype=np.uint32), (n, 2))
        inp[:, 4] = np.broadcast_to(np.asarray(frame_seed, dtype=np.uint32), (n,))
        inp[:, 5] = np.broadcast_to(np.asarray(seed_key, dtype=np.uint32), (n,))
        inp[:, 6] = np.broadcast_to(np.asarray(use_pcg, dtype=bool), (n,))
        out = np.zeros((n, 2), dtype=np.uint32)
        self.kernel.run([self.sobol_v, self.blue_noise, inp, out], n, n, op)
        return out

    def rand_u32(self, dims: Any, sample_index: Any, pixel: Any, frame_seed: Any,
                 seed_key: Any, use_pcg: Any = False) -> np.ndarray:
        return self._run(self.OP_RAND, dims, sample_index, pixel, frame_seed, seed_key,
                         use_pcg)[:, 0].copy()

    def rand_pt(self, dims: Any, sample_index: Any, pixel: Any, frame_seed: Any,
                seed_key: Any, use_pcg: Any = False) -> np.ndarray:
        out = self._run(self.OP_RAND, dims, sample_index, pixel, frame_seed, seed_key, use_pcg)
        return out[:, 1].copy().view(np.float32)

    def sobol_u32(self, dim: Any, index: Any) -> np.ndarray:
        return self._run(self.OP_SOBOL, dim, index)[:, 0].copy()

    def unit_float(self, x: Any) -> np.ndarray:
        return self._run(self.OP_UNIT_FLOAT, x)[:, 1].copy().view(np.float32)


# ---- MIS ---------------------------------------------------------------------------------------
class MisKernels:
    def __init__(self, ctx: Any, shader_dir: Path | None = None, cache: Path | None = None
                 ) -> None:
        self.kernel = Kernel(ctx, "mis", 2, "I", shader_dir, cache)

    def power_heuristic(self, a: Any, b: Any) -> tuple[np.ndarray, np.ndarray]:
        """(power_heuristic(a, b), power_heuristic(b, a))."""
        n = _n(a, b)
        inp = np.zeros((n, 2), dtype=np.float32)
        inp[:, 0] = np.broadcast_to(_f32(a), (n,))
        inp[:, 1] = np.broadcast_to(_f32(b), (n,))
        out = np.zeros((n, 2), dtype=np.float32)
        self.kernel.run([inp, out], n, n)
        return out[:, 0].copy(), out[:, 1].copy()


@dataclass
class ShadingInputs:
    """One shading point per element, world space (see glsl/shading_mis.comp)."""

    material: BrdfMaterial
    ns: np.ndarray  # (n, 3)
    ng: np.ndarray  # (n, 3)
    v: np.ndarray  # (n, 3) towards the viewer
    u_brdf: np.ndarray  # (n, 4): lobe, u0, u1, roulette
    u_env: np.ndarray  # (n, 3): coin, u, v
    r_env: np.ndarray  # (n,) uint32 texel pick


SHADE_FIELDS = ("nee", "light", "nee_fresh", "nee_fresh2", "nee_miss", "cont", "cont_dir",
                "cont_fresh", "cont_miss", "cont_fresh2", "cont_ref", "weights")


class ShadingMisKernels:
    """The closest-hit's env NEE and continuation and the miss shader's MIS, through the include
    functions the stages call (glsl/shading_mis.comp). Results: a dict of (n, 4) float32 arrays
    named as the fields of ShadeOut."""

    def __init__(self, ctx: Any, table: EnvTable, shader_dir: Path | None = None,
                 cache: Path | None = None) -> None:
        self.table = table
        self.kernel = Kernel(ctx, "shading_mis", 6, "IIIIfff", shader_dir, cache)

    def run(self, x: ShadingInputs) -> dict[str, np.ndarray]:
        n = len(x.r_env)
        m = x.material
        inp = np.zeros((n, 7, 4), dtype=np.float32)
        inp[:, 0, :3] = np.broadcast_to(_f32(m.base_color), (n, 3))
        inp[:, 0, 3] = np.broadcast_to(_f32(m.metallic), (n,))
        inp[:, 1, :3] = x.ns
        inp[:, 1, 3] = np.broadcast_to(_f32(m.roughness), (n,))
        inp[:, 2, :3] = x.ng
        inp[:, 3, :3] = x.v
        inp[:, 4, :] = x.u_brdf
        inp[:, 5, :3] = x.u_env
        inp[:, 6, :].view(np.uint32)[:, 0] = np.asarray(x.r_env, dtype=np.uint32)
        out = np.zeros((n, len(SHADE_FIELDS), 4), dtype=np.float32)
        t = self.table
        w, h, c, s, scale = t.push()
        self.kernel.run([t.q, t.alias, t.pmf, t.rgb.reshape(-1), inp, out], n, n, w, h, 0, c, s,
                        scale)
        return {k: out[:, i, :] for i, k in enumerate(SHADE_FIELDS)}
