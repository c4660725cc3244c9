"""Blue-noise rank texture by Ulichney's void-and-cluster method (1993).

Energy of pixel p is sum over minority pixels q of a toroidal Gaussian G(p - q). The energy
map is kept up to date incrementally: toggling pixel q adds/subtracts G shifted to q, which
is a plain slice of a 2×2-tiled kernel (a view, so no roll/FFT allocation per step).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vpt_common.atomic_write import atomic_file
from vpt_common.cache import cache_root

# Bump when the algorithm or its parameters change so stale caches are not reused.
BLUE_NOISE_VERSION = 1
SIGMA = 1.5
INITIAL_FRACTION = 0.1


def _cache_path(size: int, seed: int) -> Path:
    return cache_root() / f"blue_noise_v{BLUE_NOISE_VERSION}_{size}x{size}_seed{seed}.npy"


def _tiled_kernel(size: int, sigma: float) -> np.ndarray:
    """2size×2size tiling of the toroidal Gaussian centred at (0, 0).

    ``K2[size - y : 2 size - y, size - x : 2 size - x]`` is G shifted to (y, x).
    """
    d = np.arange(size)
    d = np.minimum(d, size - d).astype(np.float64)  # wrapped distance on the torus
    g1 = np.exp(-(d * d) / (2.0 * sigma * sigma))
    k = np.outer(g1, g1)  # separable: exp(-(dx²+dy²)/2σ²)
    return np.tile(k, (2, 2))


class _Energy:
    """Energy map plus two masked copies so the extremum searches are a single arg{min,max}."""

    def __init__(self, ones: np.ndarray, k2: np.ndarray) -> None:
        self.n = ones.shape[0]
        self.k2 = k2
        self.ones = ones.copy()
        # Initial energy via FFT once (circular convolution); later updates are incremental.
        k = k2[: self.n, : self.n]
        e = np.real(np.fft.ifft2(np.fft.fft2(ones.astype(np.float64)) * np.fft.fft2(k)))
        # void search: minority pixels excluded (+inf); cluster search: majority excluded (-inf).
        self.void = np.where(ones, np.inf, e)
        self.cluster = np.where(ones, e, -np.inf)

    def _kernel_at(self, idx: int) -> np.ndarray:
        y, x = divmod(idx, self.n)
        n = self.n
        return self.k2[n - y : 2 * n - y, n - x : 2 * n - x]

    def largest_void(self) -> int:
        return int(self.void.argmin())

    def tightest_cluster(self) -> int:
        return int(self.cluster.argmax())

    def add(self, idx: int) -> None:
        k = self._kernel_at(idx)
        self.void += k
        self.cluster += k
        y, x = divmod(idx, self.n)
        self.cluster[y, x] = self.void[y, x]
        self.void[y, x] = np.inf
        self.ones[y, x] = True

    def remove(self, idx: int) -> None:
        k = self._kernel_at(idx)
        self.void -= k
        self.cluster -= k
        y, x = divmod(idx, self.n)
        self.void[y, x] = self.cluster[y, x]
        self.cluster[y, x] = -np.inf
        self.ones[y, x] = False


def generate_blue_noise(size: int = 128, seed: int = 0, sigma: float = SIGMA) -> np.ndarray:
    """Void-and-cluster ranks (size, size) uint32 in 0..size²-1, uncached."""
    if size < 2:
        raise ValueError("size must be >= 2")
    total = size * size
    k2 = _tiled_kernel(size, sigma)
    rng = np.random.default_rng(seed)

    # Initial binary pattern: ~10% random ones, relaxed until removing the tightest cluster
    # and filling the largest void hit the same pixel.
    n_ones = max(1, round(total * INITIAL_FRACTION))
    ones = np.zeros(total, dtype=bool)
    ones[rng.choice(total, size=n_ones, replace=False)] = True
    proto = _Energy(ones.reshape(size, size), k2)
    for _ in range(10 * total):  # guard; converges in far fewer swaps in practice
        c = proto.tightest_cluster()
        proto.remove(c)
        v = proto.largest_void()
        proto.add(v)
        if v == c:
            break

    ranks = np.empty(total, dtype=np.uint32)
    flat_proto = proto.ones.reshape(-1)

    # Phase 1: strip the prototype's tightest clusters, ranking n_ones-1 down to 0.
    e = _Energy(proto.ones, k2)
    for r in range(n_ones - 1, -1, -1):
        c = e.tightest_cluster()
        e.remove(c)
        ranks[c] = r

    # Phase 2 (up to half full) and phase 3 (the rest): fill from the prototype upward.
    # Phase 3 formally swaps roles and inserts the tightest cluster of zeros under the
    # zeros' energy; since zeros' energy = sum(G) - ones' energy, that is exactly the
    # largest void of the ones, so one loop serves both (ties break identically by index).
    e = _Energy(proto.ones, k2)
    for r in range(n_ones, total):
        v = e.largest_void()
        e.add(v)
        ranks[v] = r

    assert flat_proto.sum() == n_ones
    return ranks.reshape(size, size)


def blue_noise_texture(size: int = 128, seed: int = 0, use_cache: bool = True) -> np.ndarray:
    """Cached void-and-cluster rank texture, (size, size) uint32 in 0..size²-1."""
    path = _cache_path(size, seed)
    if use_cache and path.is_file():
        try:
            tex = np.load(path)
            if tex.shape == (size, size) and tex.dtype == np.uint32:
                return tex
        except (OSError, ValueError):
            pass  # corrupt or truncated cache: regenerate below
    tex = generate_blue_noise(size, seed)
    if use_cache:
        # Write-then-rename so concurrent processes never read a half-written file.
        with atomic_file(path) as tmp, open(tmp, "wb") as f:
            np.save(f, tex)  # a file object: np.save would append .npy to a name
    return tex


def blue_noise_offsets_u32(tex: np.ndarray) -> np.ndarray:
    """Map ranks to stratified uint32 offsets floor((rank + 0.5) / N · 2³²), N = tex.size."""
    n = tex.size
    if n > 2**31:
        raise ValueError("texture too large for exact 64-bit arithmetic")
    r = np.asarray(tex, dtype=np.uint64)
    # Integer form of (rank + 0.5) / N * 2**32, exact for any N (float would round).
    return (((np.uint64(2) * r + np.uint64(1)) << np.uint64(32)) // np.uint64(2 * n)).astype(
        np.uint32
    )
