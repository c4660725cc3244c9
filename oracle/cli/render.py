"""`vpt render`: progressive path tracing of one scene on lavapipe (or a GPU)."""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from oracle.cli.common import add_scene_options, resolve, write_json
from oracle.cli.limits import MAX_SPP, check_finite, check_int
from oracle.cli.output_paths import check_output_file
from oracle.imageio import git_revision, write_exr, write_png_preview
from vulkan_pt.renderer import SAMPLERS, PassOptions, Renderer

REPO = Path(__file__).resolve().parents[2]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help="render a scene with the Vulkan path tracer",
        description="Render a scene with the Vulkan ray-tracing reference view.",
    )
    add_scene_options(p)
    p.add_argument("--spp", type=int, help="samples per pixel (default: manifest, else 64)")
    p.add_argument(
        "--max-clamp",
        type=float,
        default=10.0,
        help="firefly clamp on a sample's max channel; 0 disables (default 10)",
    )
    p.add_argument("--sampler", choices=SAMPLERS, default="sobol")
    p.add_argument("--no-env-sampling", action="store_true", help="disable env NEE (BSDF only)")
    p.add_argument(
        "--directional-lights",
        choices=("auto", "on", "off"),
        default="auto",
        help="auto: the manifest's choice, else on only without env sampling",
    )
    p.add_argument("--denoise", action="store_true", help="also write an OIDN-denoised EXR")
    p.add_argument(
        "--denoise-every",
        type=int,
        default=0,
        help="with --denoise: also denoise asynchronously every N samples",
    )
    p.add_argument("-o", "--output", type=Path, help="output EXR (default out/SCENE.exr)")
    p.add_argument("--stats-json", type=Path, help="write statistics, pipeline and features")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe")
    p.add_argument("--shader-dir", type=Path, help="directory with the five GLSL stages")
    p.add_argument(
        "--validation",
        action="store_true",
        help="enable VK_LAYER_KHRONOS_validation and report its messages",
    )
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    loaded = resolve(args, args.spp)
    settings = loaded.settings
    if args.no_env_sampling or args.directional_lights != "auto":
        lights = {"auto": settings.directional_lights, "on": True, "off": False}
        settings = replace(
            settings,
            env_sampling=not args.no_env_sampling,
            directional_lights=lights[args.directional_lights],
        )
    check_finite("--max-clamp", args.max_clamp, 0.0)
    check_int("--denoise-every", args.denoise_every, 0, MAX_SPP)
    out = args.output or Path("out") / f"{args.scene.stem}.exr"
    check_output_file(out, "-o/--output", suffix=".exr")
    if args.stats_json is not None:
        check_output_file(args.stats_json, "--stats-json")
    options = PassOptions(
        max_clamp=args.max_clamp,
        sampler=args.sampler,
        device=args.device,
        shader_dir=args.shader_dir,
        validation=args.validation,
    )
    t0 = time.perf_counter()
    renderer = Renderer(loaded.scene, settings, options)
    setup_seconds = time.perf_counter() - t0

    denoiser = None
    if args.denoise:
        from vulkan_pt.denoise import Denoiser

        denoiser = Denoiser(
            readback=lambda: (renderer.accumulation(), renderer.albedo(), renderer.normal()),
            upload=renderer.upload_denoised,
            auto_every=args.denoise_every or None,
        )
    on_batch = None
    if denoiser is not None and args.denoise_every:

        def on_batch(total: int) -> None:
            denoiser.notify_samples(total)
            denoiser.poll()

    stats = renderer.render(settings.spp, progress=not args.no_progress, on_batch=on_batch)

    image = renderer.accumulation()
    header = {
        "vpt_scene": str(args.scene),
        "vpt_settings": json.dumps(settings.to_json(), sort_keys=True),
        "vpt_options": json.dumps({"max_clamp": options.max_clamp, "sampler": options.sampler}),
        "vpt_seed": str(settings.seed),
        "vpt_spp": str(renderer.sample_count),
        "vpt_git_revision": git_revision(REPO),
        "vpt_device": renderer.context.device_name,
    }
    write_exr(
        out,
        image,
        header,
        extra_channels={
            "albedo": renderer.albedo(),
            "normal": renderer.normal(),
            "invalid_samples": renderer.invalid_sample_counts(),
        },
    )
    write_png_preview(out.with_suffix(".png"), image)
    denoised_path = None
    if denoiser is not None:
        denoiser.wait()
        denoiser.request()
        denoiser.wait()
        denoised_path = out.with_name(out.stem + ".denoised.exr")
        write_exr(denoised_path, renderer.denoised(), header)
        write_png_preview(denoised_path.with_suffix(".png"), renderer.denoised())

    report = {
        "scene": str(args.scene),
        "output": str(out),
        "denoised_output": str(denoised_path) if denoised_path else None,
        "settings": settings.to_json(),
        "options": {
            "max_clamp": options.max_clamp,
            "sampler": options.sampler,
            "device": options.device,
        },
        "spp": renderer.sample_count,
        "stats": stats.to_json(),
        "setup_seconds": setup_seconds,
        "pipeline": renderer.pipeline_info(),
        "device": renderer.device_info(),
        "triangles": loaded.scene.triangle_count,
        "image": {"finite": bool(np.isfinite(image).all()), "mean": float(np.mean(image))},
        "directional_lights": renderer.directional_lights,
    }
    if options.validation:
        report["validation"] = {
            "errors": renderer.context.validation_errors,
            "warnings": renderer.context.validation_warnings,
            "messages": list(renderer.context.validation_messages),
        }
    if args.stats_json:
        write_json(args.stats_json, report)
    s = stats
    print(
        f"{out}: {renderer.sample_count} spp, {s.ms_per_frame:.1f} ms/frame, "
        f"{s.rays_per_second / 1e6:.2f} Mrays/s, {s.paths_per_second / 1e6:.3f} Mpaths/s, "
        f"NaN {s.nan_samples} Inf {s.inf_samples} negative {s.negative_samples}"
    )
    if options.validation and renderer.context.validation_errors:
        return 1
    return 0
