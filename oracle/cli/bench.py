"""`vpt bench`: throughput figures (paths/s, rays/s, ms/frame) and the BLAS build time of a
2 M-triangle mesh. Figures only: nothing here asserts a speed."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from oracle.cli.common import DEFAULT_SCENE, add_camera_option, write_json
from oracle.cli.limits import MAX_BENCH_TRIANGLES, MAX_SPP, check_image_size, check_int
from oracle.cli.output_paths import check_output_file
from scenes import load_scene
from scenes.model import Camera, Instance, Material, Mesh, Scene
from scenes.settings import RenderSettings
from vulkan_pt.renderer import PassOptions, Renderer


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench",
        help="print throughput and BLAS build figures",
        description="Benchmark the Vulkan pass: paths/s, rays/s, ms/frame, BLAS.",
    )
    p.add_argument("--scene", type=Path, default=DEFAULT_SCENE)
    add_camera_option(p)
    p.add_argument("--size", type=int, default=256, help="image side (default 256)")
    p.add_argument("--frames", type=int, default=16)
    p.add_argument("--blas-triangles", type=int, default=2_000_000)
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe")
    p.add_argument("--json", type=Path, help="write the figures as JSON")
    p.set_defaults(handler=run)


def sphere_mesh(triangles: int) -> Mesh:
    """A UV sphere with about `triangles` triangles, in a random order (the sort must fix it)."""
    n = int(np.sqrt(triangles / 2))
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


def check_options(args: argparse.Namespace) -> None:
    """Before any work: the sizes (memory), the frame count, the output path."""
    check_image_size(args.size, args.size, options=("--size", "--size"))
    check_int("--frames", args.frames, 1, MAX_SPP)
    check_int("--blas-triangles", args.blas_triangles, 2, MAX_BENCH_TRIANGLES)
    if args.json is not None:
        check_output_file(args.json, "--json")


def run(args: argparse.Namespace) -> int:
    check_options(args)
    scene, manifest = load_scene(args.scene, camera=args.camera)
    settings = RenderSettings(
        width=args.size,
        height=args.size,
        spp=args.frames,
        max_bounces=manifest.max_bounces if manifest else 8,
        directional_lights=manifest.directional_lights if manifest else None,
    )
    options = PassOptions(max_clamp=0.0, device=args.device)
    r = Renderer(scene, settings, options)
    r.render(1)  # warm-up: pipeline compilation happens at the first trace on lavapipe
    stats = r.render(args.frames)

    big = Scene(
        meshes=[sphere_mesh(args.blas_triangles)],
        instances=[Instance(0, np.eye(4))],
        materials=[Material()],
        camera=Camera(np.eye(4), 0.8),
    )
    big.instances[0].to_world[2, 3] = -3.0
    rb = Renderer(big, RenderSettings(width=64, height=64, spp=1), options, context=r.context)
    figures = {
        "device": r.context.device_name,
        "scene": str(args.scene),
        "size": args.size,
        "frames": args.frames,
        "max_bounces": settings.max_bounces,
        "ms_per_frame": stats.ms_per_frame,
        "paths_per_second": stats.paths_per_second,
        "rays_per_second": stats.rays_per_second,
        "rays_per_path": stats.rays / max(stats.paths, 1),
        "blas_triangles": rb.device_scene.triangle_count,
        "blas_build_seconds": rb.device_scene.blas_build_seconds,
        "blas_upload_total_seconds": rb.upload_seconds,
    }
    print(json.dumps(figures, indent=2))
    if args.json:
        write_json(args.json, figures)
    return 0
