"""Checks of include/random.glsl through the kernels.

- uniformity across pixels: for each dimension (Sobol dims 0..127 and PCG dims >= 128, both
  samplers) and a few sample indices, rand_pt over a window of pixels, chi-square against
  uniform. Blue-noise rotations are stratified over the 128 x 128 tile, so Sobol dimensions
  come out more uniform than chance (a small statistic): the test is one-sided, as it must be;
  the window is deliberately not the tile.
- uniformity across frames: at fixed pixels, the after-reset sequence (sample index 0, frame
  seed k0 + k, which the golden-ratio scrambling must spread) for Sobol dimensions, and the
  renderer's sequence (sample index k with frame seed k0 + k) for the PCG sampler. PCG numbers
  do not depend on the frame seed at all (pcg_u32 hashes the sample index only), so the
  after-reset sequence does not apply to them. The renderer's sequence for Sobol dimensions
  (the rotation changes every frame) is checked by ``sequences=("renderer",)``.
- range: every value in [0, 1), including sample index 2^32 - 1, frame seeds around 2^31 and
  2^32 - 1, and u32_to_unit_float of the top u32 values.
- Sobol: sobol_u32 equals sobol_points_uint32 (and scipy) for the first 1024 points of all 128
  dimensions, and at indices around 2^24 and 2^32 - 1.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import qmc

from oracle.stats.checks import CheckResult
from oracle.stats.chi2 import pearson
from oracle.stats.corrections import sidak
from oracle.stats.levels import LEVELS
from vulkan_pt.harness.kernels import RandomKernels
from vulkan_pt.sampler import SOBOL_DIMS, sobol_direction_numbers, sobol_points_uint32

DIMS = np.arange(SOBOL_DIMS + 8)  # every Sobol dimension and a few PCG ones beyond
SEED_KEY = 0x5EED1234


def _uniform_p(values: np.ndarray, bins: int) -> float:
    obs = np.bincount(np.minimum((values * bins).astype(np.int64), bins - 1), minlength=bins)
    return pearson(obs, np.full(bins, len(values) / bins)).p_value


def _summarise(name: str, cases: list[tuple[str, float]], alpha: float) -> CheckResult:
    level = sidak(alpha, len(cases))
    label, p = min(cases, key=lambda c: c[1])
    fails = [c for c, q in cases if not q >= level]
    return CheckResult(name, not fails,
                       f"smallest p {p:.3g} at {label} over {len(cases)} tests (Šidák level "
                       f"{level:.3g}); failing: {fails[:5]}", p,
                       {"failing": fails, "level": level})


def uniformity_pixels(k: RandomKernels, alpha: float = LEVELS["sampler"].alpha,
                      bins: int = 32,
                      window: tuple[int, int, int, int] = (5, 3, 96, 96),
                      sample_indices: tuple[int, ...] = (0, 5, 1000, 2**31 + 7),
                      frame_seed: int = 12345) -> CheckResult:
    x0, y0, w, h = window
    px, py = np.meshgrid(np.arange(x0, x0 + w), np.arange(y0, y0 + h))
    pix = np.stack([px.reshape(-1), py.reshape(-1)], axis=1)
    cases = []
    for pcg in (False, True):
        for si in sample_indices:
            dims = np.repeat(DIMS, len(pix))
            vals = k.rand_pt(dims, si, np.tile(pix, (len(DIMS), 1)), frame_seed, SEED_KEY, pcg)
            vals = vals.reshape(len(DIMS), -1)
            for d in DIMS:
                cases.append((f"{'pcg' if pcg else 'sobol'} dim {d} sample {si}",
                              _uniform_p(vals[d], bins)))
    return _summarise("sampler_uniformity_pixels", cases, alpha)


def uniformity_frames(k: RandomKernels, alpha: float = LEVELS["sampler"].alpha,
                      bins: int = 32,
                      frames: int = 4096, first_seed: int = 2**31 - 100,
                      pixels: tuple[tuple[int, int], ...] = ((0, 0), (77, 13)),
                      sequences: tuple[str, ...] = ("after_reset", "renderer_pcg")
                      ) -> CheckResult:
    """``sequences``: "after_reset" (Sobol dims), "renderer" (Sobol dims, sample index k with
    frame seed k0 + k), "renderer_pcg" (PCG sampler, all dims)."""
    f = np.arange(frames, dtype=np.uint64)
    seeds = ((first_seed + f) % 2**32).astype(np.uint32)
    cases = []
    plan = {"after_reset": (False, True), "renderer": (False, False),
            "renderer_pcg": (True, False)}
    for pcg, after_reset in (plan[s] for s in sequences):
        dims = DIMS if not after_reset else DIMS[DIMS < SOBOL_DIMS]
        for p in pixels:
            si = np.zeros(frames, dtype=np.uint32) if after_reset else f.astype(np.uint32)
            vals = k.rand_pt(np.repeat(dims, frames), np.tile(si, len(dims)), p,
                             np.tile(seeds, len(dims)), SEED_KEY, pcg)
            vals = vals.reshape(len(dims), frames)
            seq = "after reset" if after_reset else "renderer"
            for i, d in enumerate(dims):
                cases.append((f"{'pcg' if pcg else 'sobol'} dim {d} pixel {p} {seq}",
                              _uniform_p(vals[i], bins)))
    return _summarise("sampler_uniformity_frames", cases, alpha)


def value_range(k: RandomKernels, n_random: int = 200_000, seed: int = 3) -> CheckResult:
    rng = np.random.default_rng(seed)
    edge_si = np.array([0, 1, 2**24, 2**31 - 1, 2**31, 2**32 - 2, 2**32 - 1], dtype=np.uint64)
    edge_fs = np.array([0, 1, 2**31 - 2, 2**31 - 1, 2**31, 2**31 + 1, 2**32 - 1],
                       dtype=np.uint64)
    si, fs, d = np.meshgrid(edge_si, edge_fs, DIMS, indexing="ij")
    si, fs, d = si.reshape(-1), fs.reshape(-1), d.reshape(-1)
    si = np.concatenate([si, rng.integers(0, 2**32, n_random, dtype=np.uint64)])
    fs = np.concatenate([fs, rng.integers(0, 2**32, n_random, dtype=np.uint64)])
    d = np.concatenate([d, rng.integers(0, 256, n_random)])
    pix = rng.integers(0, 4096, (len(d), 2))
    lo, hi = np.inf, -np.inf
    for pcg in (False, True):
        v = k.rand_pt(d, si.astype(np.uint32), pix, fs.astype(np.uint32), SEED_KEY, pcg)
        lo, hi = min(lo, float(v.min())), max(hi, float(v.max()))
    top = np.arange(2**32 - 4096, 2**32, dtype=np.uint64)
    x = np.concatenate([top, [0, 1, 2**31], rng.integers(0, 2**32, n_random, dtype=np.uint64)])
    uf = k.unit_float(x.astype(np.uint32))
    ok = 0.0 <= lo and hi < 1.0 and 0.0 <= float(uf.min()) and float(uf.max()) < 1.0
    return CheckResult("sampler_range", ok,
                       f"rand_pt in [{lo:.9g}, {hi:.9g}]; u32_to_unit_float in "
                       f"[{float(uf.min()):.9g}, {float(uf.max()):.9g}] (must lie in [0, 1))",
                       max(hi, float(uf.max())))


def sobol_exact(k: RandomKernels, n_points: int = 1024) -> CheckResult:
    v = sobol_direction_numbers()
    dims = np.arange(SOBOL_DIMS)
    idx = np.arange(n_points)
    gpu = k.sobol_u32(np.repeat(dims, n_points), np.tile(idx, SOBOL_DIMS))
    gpu = gpu.reshape(SOBOL_DIMS, n_points).T
    ours = sobol_points_uint32(v, n_points)
    scipy_pts = np.round(qmc.Sobol(d=SOBOL_DIMS, scramble=False, bits=32).random(n_points)
                         * 2.0**32).astype(np.uint64)
    far_idx = np.concatenate([np.arange(2**24 - 16, 2**24 + 16), np.arange(2**32 - 32, 2**32)])
    far_gpu = k.sobol_u32(np.repeat(dims, len(far_idx)), np.tile(far_idx, SOBOL_DIMS).astype(
        np.uint32)).reshape(SOBOL_DIMS, -1).T
    far_ref = np.concatenate([sobol_points_uint32(v, 32, start=2**24 - 16),
                              sobol_points_uint32(v, 32, start=2**32 - 32)])
    mism = int(np.count_nonzero(gpu != ours))
    mism_scipy = int(np.count_nonzero(gpu.astype(np.uint64) != scipy_pts))
    mism_far = int(np.count_nonzero(far_gpu != far_ref))
    ok = mism == 0 and mism_scipy == 0 and mism_far == 0
    return CheckResult("sobol_exact", ok,
                       f"mismatches: {mism} vs sobol_points_uint32, {mism_scipy} vs scipy "
                       f"(first {n_points} points x {SOBOL_DIMS} dims), {mism_far} at indices "
                       f"near 2^24 and 2^32 - 1", float(mism + mism_scipy + mism_far))
