"""`vpt render`: progressive path tracing of one scene on lavapipe (or a GPU)."""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from oracle.cli.common import add_scene_options, check_shader_dir, resolve, write_json
from oracle.cli.limits import check_finite
from oracle.cli.output_paths import check_output_file
from oracle.cli.render_denoise import RenderDenoiser
from oracle.cli.render_output import provenance, write_denoised, write_render
from scenes.settings import DEFAULT_SPP, MAX_SPP, RenderSettings, check_int
from vulkan_pt.renderer import SAMPLERS, PassOptions, Renderer


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help="render a scene with the Vulkan path tracer",
        description="Render a scene with the Vulkan ray-tracing reference view.",
    )
    add_scene_options(p, seed_help="the seed of this one render: the Sobol sampler's "
                      "per-render shift, or the PCG hash's key (default 0)")
    p.add_argument("--spp", type=int,
                   help=f"samples per pixel (default: manifest, else {DEFAULT_SPP})")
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


def _settings(args: argparse.Namespace, settings: RenderSettings) -> RenderSettings:
    """The sampling switches of this command on top of the resolved settings."""
    if not (args.no_env_sampling or args.directional_lights != "auto"):
        return settings
    lights = {"auto": settings.directional_lights, "on": True, "off": False}
    return replace(settings, env_sampling=not args.no_env_sampling,
                   directional_lights=lights[args.directional_lights])


def _check(args: argparse.Namespace) -> Path:
    """The options resolve_settings does not see; returns the output path."""
    check_finite("--max-clamp", args.max_clamp, 0.0)
    check_int("--denoise-every", args.denoise_every, 0, MAX_SPP)
    check_shader_dir(args.shader_dir)
    out = args.output or Path("out") / f"{args.scene.stem}.exr"
    check_output_file(out, "-o/--output", suffix=".exr")
    if args.stats_json is not None:
        check_output_file(args.stats_json, "--stats-json")
    return out


def run(args: argparse.Namespace) -> int:
    loaded = resolve(args, args.spp)
    settings = _settings(args, loaded.settings)
    out = _check(args)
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

    denoiser = RenderDenoiser(renderer, args.denoise_every) if args.denoise else None
    stats = renderer.render(settings.spp, progress=not args.no_progress,
                            on_batch=denoiser.on_batch if denoiser else None)

    header = provenance(args.scene, settings, options, renderer)
    image = write_render(out, renderer, header)
    denoised_path = write_denoised(out, denoiser.final(), header) if denoiser else None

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
