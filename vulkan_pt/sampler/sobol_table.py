"""Sobol' direction numbers (Joe–Kuo 6, as shipped with scipy) for the GPU sampler.

The GPU computes point ``n`` of dimension ``d`` as the XOR of ``v[d, k]`` over the set bits
``k`` of ``gray(n) = n ^ (n >> 1)``; this matches the order scipy's ``qmc.Sobol`` emits
unscrambled points in, so scipy serves as the reference.
"""

from __future__ import annotations

import importlib.util
from functools import cache
from pathlib import Path

import numpy as np

SOBOL_DIMS = 128
SOBOL_BITS = 32


@cache
def _joe_kuo() -> tuple[np.ndarray, np.ndarray]:
    """(poly, vinit) from scipy's bundled table.

    ``poly[d]`` encodes the primitive polynomial including its leading and constant terms
    (Joe–Kuo's file stores only the interior coefficients ``a``), so its degree is
    ``bit_length(poly) - 1``. ``vinit[d, :degree]`` are the odd initial m_k.
    """
    # The file is located without importing scipy.stats: that import alone took 0.5 s of every
    # Renderer's set-up (docs/performance.md, one-time costs).
    spec = importlib.util.find_spec("scipy")
    if spec is None or not spec.submodule_search_locations:
        raise ImportError("scipy is needed for the Sobol direction numbers")
    path = Path(spec.submodule_search_locations[0]) / "stats" / "_sobol_direction_numbers.npz"
    with np.load(path) as z:
        return z["poly"].astype(np.int64), z["vinit"].astype(np.int64)


def sobol_direction_numbers(dims: int = SOBOL_DIMS, bits: int = SOBOL_BITS) -> np.ndarray:
    """(dims, bits) uint32 direction numbers, left-aligned: ``v[d, k] = m_k << (31 - k)``."""
    poly, vinit = _joe_kuo()
    if not 1 <= dims <= len(poly):
        raise ValueError(f"dims must be in [1, {len(poly)}]")
    if not 1 <= bits <= 32:
        raise ValueError("bits must be in [1, 32]")
    m = np.zeros((dims, bits), dtype=np.int64)
    # Dimension 0 is van der Corput (all m_k = 1); scipy ignores its table row.
    m[0, :] = 1
    for d in range(1, dims):
        p = int(poly[d])
        s = p.bit_length() - 1
        m[d, : min(s, bits)] = vinit[d, : min(s, bits)]
        # Bratley–Fox recurrence: m_j = m_{j-s} ^ XOR_k [a_k] 2^k m_{j-k}, same as scipy's loop.
        for j in range(s, bits):
            new = int(m[d, j - s])
            for k in range(1, s + 1):
                if (p >> (s - k)) & 1:
                    new ^= int(m[d, j - k]) << k
            m[d, j] = new
    shifts = 31 - np.arange(bits, dtype=np.int64)
    return (m << shifts).astype(np.uint32)


def sobol_points_uint32(v: np.ndarray, n_points: int, start: int = 0) -> np.ndarray:
    """Reference for the GPU: points ``start .. start+n_points-1`` as (n_points, dims) uint32."""
    v = np.asarray(v, dtype=np.uint32)
    dims, bits = v.shape
    if start < 0 or n_points < 0 or start + n_points > 2**bits:
        raise ValueError(f"point indices must lie in [0, 2**{bits})")
    n = np.arange(start, start + n_points, dtype=np.uint64)
    gray = n ^ (n >> np.uint64(1))
    out = np.zeros((n_points, dims), dtype=np.uint32)
    for k in range(bits):
        sel = ((gray >> np.uint64(k)) & np.uint64(1)).astype(bool)
        out[sel] ^= v[:, k]
    return out


def sobol_table_bytes() -> bytes:
    """The 128×32 table as little-endian uint32, laid out [dim][bit] (16 KiB)."""
    return sobol_direction_numbers(SOBOL_DIMS, SOBOL_BITS).astype("<u4").tobytes()
