"""One-time costs against their size: BLAS build (host ordering + lavapipe's build) against the
triangle count, and the environment's alias table (host weights + Vose build) against the map
size. Figures only; nothing here asserts a speed."""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import asdict, dataclass

import numpy as np

from scenes.model import EnvMap, Mesh

BLAS_TRIANGLES = (1_000, 10_000, 100_000, 1_000_000, 2_000_000)
ALIAS_SIZES = ((1024, 512), (2048, 1024), (4096, 2048), (8192, 4096))


def sphere_mesh(triangles: int) -> Mesh:
    """A UV sphere with about `triangles` triangles, in a random order (the sort must fix it)."""
    n = max(1, int(np.sqrt(triangles / 2)))
    theta = np.linspace(0, np.pi, n + 1)
    phi = np.linspace(0, 2 * np.pi, n + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    pos = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + j).reshape(-1)
    b, c, d = a + 1, a + n + 1, a + n + 2
    idx = np.concatenate([np.stack([a, c, b], 1), np.stack([b, c, d], 1)])
    idx = idx[np.random.default_rng(0).permutation(len(idx))]
    return Mesh(
        "bench_sphere",
        pos.astype(np.float32),
        idx.astype(np.uint32),
        0,
        normals=pos.astype(np.float32),
    )


@dataclass(frozen=True)
class BlasPoint:
    triangles: int
    order: str  # the primitive order submitted (PassOptions.primitive_order)
    order_s: float  # host: the triangle ordering before the build
    build_s: float  # vkCmdBuildAccelerationStructuresKHR, submitted and waited for
    total_s: float  # order + build

    def to_json(self) -> dict[str, float]:
        return asdict(self)


@dataclass(frozen=True)
class AliasPoint:
    width: int
    height: int
    weights_s: float  # host: gpu_scene.env_sampling_weights (numpy)
    build_s: float  # host: the Vose alias table (C++)
    total_s: float  # weights + build

    def to_json(self) -> dict[str, float]:
        return asdict(self)


def _core():
    from vulkan_pt import _core

    return _core


ORDERS = ("median", "morton")


def blas_point(context, triangles: int, order: str = "median") -> BlasPoint:
    from vulkan_pt.gpu_scene import pack_vertices

    core = _core()
    kind = core.PrimitiveOrder.MORTON if order == "morton" else core.PrimitiveOrder.MEDIAN_SPLIT
    mesh = sphere_mesh(triangles)
    g = core.GpuScene(context, kind)
    g.add_mesh(pack_vertices(mesh), np.ascontiguousarray(mesh.indices), 0, True)
    sort, build = float(g.blas_order_seconds), float(g.blas_build_seconds)
    return BlasPoint(len(mesh.indices), order, sort, build, sort + build)


def alias_point(context, width: int, height: int) -> AliasPoint:
    from vulkan_pt.gpu_scene import env_sampling_weights

    rng = np.random.default_rng(width)
    # A sky-like map: a smooth gradient plus a few bright texels (a sun), float32 as loaded.
    y = np.linspace(0.0, 1.0, height, dtype=np.float32)[:, None, None]
    pixels = np.broadcast_to(0.2 + y, (height, width, 3)).astype(np.float32)
    sun = rng.integers(0, width * height, 16)
    pixels.reshape(-1, 3)[sun] = 1e4
    env = EnvMap(pixels)
    t0 = time.perf_counter()
    weights = env_sampling_weights(env)
    weights_s = time.perf_counter() - t0
    g = _core().GpuScene(context)
    g.set_environment(pixels, weights)
    build = float(g.alias_build_seconds)
    return AliasPoint(width, height, weights_s, build, weights_s + build)


def blas_scaling(context, counts: Iterable[int], bar=None) -> list[BlasPoint]:
    """Each count with each primitive order (the default first)."""
    out = []
    for n in counts:
        out += [blas_point(context, n, order) for order in ORDERS]
        if bar is not None:
            bar.update(1)
    return out


def alias_scaling(context, sizes: Iterable[tuple[int, int]], bar=None) -> list[AliasPoint]:
    out = []
    for w, h in sizes:
        out.append(alias_point(context, w, h))
        if bar is not None:
            bar.update(1)
    return out
