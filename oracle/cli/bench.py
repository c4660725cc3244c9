"""`vpt bench`: throughput figures (paths/s, rays/s, ms/frame) and the BLAS build time of a
2 M-triangle mesh; with `--compare`, the Vulkan pass against Mitsuba on corpus scenes
(oracle.bench). Figures only: nothing here asserts a speed."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from oracle.bench.compare import DEFAULT_SCENES, CompareConfig, WorkerError, compare, scene_path
from oracle.bench.scaling import (
    ALIAS_SIZES,
    BLAS_TRIANGLES,
    alias_scaling,
    blas_scaling,
    sphere_mesh,
)
from oracle.bench.table import one_time_table, scaling_table, throughput_table
from oracle.cli.common import (
    DEFAULT_SCENE,
    add_camera_option,
    check_shader_dir,
    require,
    write_json,
)
from oracle.cli.limits import MAX_BENCH_TRIANGLES, MAX_REPLICATES, check_finite
from oracle.cli.output_paths import check_output_file
from scenes import load_scene
from scenes.errors import InputError
from scenes.model import Camera, Instance, Material, Scene
from scenes.settings import (
    MAX_SPP,
    RenderSettings,
    check_image_size,
    check_int,
    resolve_settings,
)
from vulkan_pt.errors import DeviceError
from vulkan_pt.renderer import PassOptions, Renderer

MITSUBA_VARIANT = re.compile(r"^(scalar|llvm|cuda)(_ad)?_(rgb|spectral)$")
MAX_ALIAS_SIDE = 16384  # as the env loader's bound (16384 x 8192)
MAX_ROUNDS = 16


def _alias_size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"(\d+)x(\d+)", text)
    if not m:
        raise argparse.ArgumentTypeError(f"{text!r} is not WIDTHxHEIGHT")
    return int(m[1]), int(m[2])


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench",
        help="print throughput and BLAS build figures (--compare: against Mitsuba)",
        description="Benchmark the Vulkan pass: paths/s, rays/s, ms/frame, BLAS. With "
        "--compare: per corpus scene, the pass, its bare-traversal baseline and Mitsuba in "
        "interleaved rounds (paths/s, rays/s, ratios, equal-error time, one-time costs, peak "
        "memory), BLAS build against triangle count and alias-table build against map size.",
    )
    p.add_argument("--scene", type=Path, default=DEFAULT_SCENE)
    add_camera_option(p)
    p.add_argument("--size", type=int, default=256, help="image side (default 256)")
    p.add_argument("--frames", type=int, default=16)
    p.add_argument("--blas-triangles", type=int, default=2_000_000)
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe")
    p.add_argument("--json", type=Path, help="write the figures as JSON")
    c = p.add_argument_group("--compare")
    c.add_argument("--compare", action="store_true",
                   help="the Vulkan pass against Mitsuba on corpus scenes, in one run")
    c.add_argument("--scenes", nargs="+", default=list(DEFAULT_SCENES),
                   help=f"corpus names or manifest paths (default {' '.join(DEFAULT_SCENES)})")
    c.add_argument("--spp", type=int, default=32, help="samples per replicate (default 32)")
    c.add_argument("--replicates", type=int, default=3, help="per side and round (default 3)")
    c.add_argument("--rounds", type=int, default=2, help="interleaved rounds (default 2)")
    c.add_argument("--mitsuba-variant", default="llvm_ad_rgb",
                   help="Mitsuba variant (default llvm_ad_rgb; cuda_ad_rgb with --device gpu)")
    c.add_argument("--shader-dir", type=Path, help="the Vulkan stages under test")
    c.add_argument("--target-relmse", type=float, default=1e-3,
                   help="equal-error target (default 1e-3)")
    c.add_argument("--reference-spp", type=int, default=256,
                   help="per reference replicate (4 replicates, cached; default 256)")
    c.add_argument("--no-bare", action="store_true", help="skip the bare-traversal baseline")
    c.add_argument("--before", action="store_true",
                   help="also measure the pass configured as before the speed work (Morton-"
                   "ordered BLAS, aux writes on), in the same rounds")
    c.add_argument("--blas-counts", type=int, nargs="*", default=list(BLAS_TRIANGLES),
                   help="BLAS scaling triangle counts (none: skip)")
    c.add_argument("--alias-sizes", type=_alias_size, nargs="*", default=list(ALIAS_SIZES),
                   help="alias-table scaling map sizes WxH (none: skip)")
    p.set_defaults(handler=run)


def check_options(args: argparse.Namespace) -> None:
    """Before any work: the sizes (memory), the frame count, the output path."""
    check_image_size(args.size, args.size, options=("--size", "--size"))
    check_int("--frames", args.frames, 1, MAX_SPP)
    check_int("--blas-triangles", args.blas_triangles, 2, MAX_BENCH_TRIANGLES)
    check_int("--spp", args.spp, 1, MAX_SPP)
    check_int("--replicates", args.replicates, 1, MAX_REPLICATES)
    check_int("--rounds", args.rounds, 1, MAX_ROUNDS)
    if args.replicates * args.rounds < 2:
        raise InputError(None, "--replicates x --rounds must be >= 2 for a variance estimate")
    check_int("--reference-spp", args.reference_spp, 1, MAX_SPP)
    check_finite("--target-relmse", args.target_relmse, 1e-12, 1e3)
    if not MITSUBA_VARIANT.match(args.mitsuba_variant):
        raise InputError(None, f"--mitsuba-variant {args.mitsuba_variant!r} is not a Mitsuba "
                         "variant name (e.g. llvm_ad_rgb, cuda_ad_rgb)")
    for n in args.blas_counts:
        check_int("--blas-counts", n, 2, MAX_BENCH_TRIANGLES)
    for w, h in args.alias_sizes:
        check_int("--alias-sizes", w, 2, MAX_ALIAS_SIDE)
        check_int("--alias-sizes", h, 2, MAX_ALIAS_SIDE // 2)
    check_shader_dir(args.shader_dir)
    if args.json is not None:
        check_output_file(args.json, "--json")


def run(args: argparse.Namespace) -> int:
    check_options(args)
    if args.compare:
        return run_compare(args)
    scene, manifest = load_scene(args.scene, camera=args.camera)
    settings = resolve_settings(manifest, width=args.size, height=args.size, spp=args.frames,
                                subject=args.scene)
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
        "blas_order_seconds": rb.device_scene.blas_order_seconds,
        "blas_upload_total_seconds": rb.upload_seconds,
    }
    print(json.dumps(figures, indent=2))
    if args.json:
        write_json(args.json, figures)
    return 0


def run_compare(args: argparse.Namespace) -> int:
    paths = tuple(scene_path(s) for s in args.scenes)
    for p in paths:
        if not p.is_file():
            raise InputError(p, "no such scene (a corpus name or a manifest / glTF path)")
        load_scene(p)  # bad input is exit 2 before any worker starts
    require("mitsuba", "vpt bench --compare")
    from vulkan_pt.shader_compiler import compile_shader_set

    compile_shader_set(args.shader_dir)  # a shader that does not compile: exit 2, before workers
    from reference.mitsuba_env import init_mitsuba
    from vulkan_pt.renderer import open_context

    config = CompareConfig(
        scenes=paths, size=args.size, spp=args.spp, replicates=args.replicates,
        rounds=args.rounds, device=args.device, mitsuba_variant=args.mitsuba_variant,
        shader_dir=args.shader_dir, bare=not args.no_bare, baseline=args.before,
        target_relmse=args.target_relmse,
        reference_spp=args.reference_spp)
    context = open_context(args.device)  # exit 3 before any work when the device is missing
    init_mitsuba(args.mitsuba_variant)  # the reference renders with the compared variant
    sides = 2 + (not args.no_bare) + args.before
    steps = len(paths) * args.rounds * sides
    with tqdm(total=steps, desc="vpt bench --compare", unit="round", file=sys.stderr) as bar:
        try:
            scenes = compare(config, say=lambda m: bar.set_postfix_str(m, refresh=True), bar=bar)
        except WorkerError as e:  # a renderer that cannot run here: one line, exit code 3
            raise DeviceError(str(e)) from e
    with tqdm(total=len(args.blas_counts) + len(args.alias_sizes), desc="vpt bench scaling",
              unit="size", file=sys.stderr) as bar:
        blas = [b.to_json() for b in blas_scaling(context, args.blas_counts, bar)]
        alias = [a.to_json() for a in alias_scaling(context, args.alias_sizes, bar)]
    figures = {
        "device": context.device_name, "driver": context.driver_name,
        "mitsuba_variant": args.mitsuba_variant, "config": config.to_json(),
        "memory_method": "VmHWM (peak RSS) of each side's own worker process, bytes",
        "scenes": scenes, "blas_scaling": blas, "alias_scaling": alias,
    }
    print(throughput_table(scenes))
    print()
    print(one_time_table(scenes))
    print()
    print(scaling_table(blas, alias))
    if args.json:
        write_json(args.json, figures)
    return 0
