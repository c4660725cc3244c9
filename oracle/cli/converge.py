"""`vpt converge`: error against run time and sample count, both renderers, per scene — the
measurements `vpt report` plots (oracle/verdicts/convergence/converge.py). Writes DIR/converge.json
and
the equal-time images and the reference as EXR beside it.

Exit status: 0 measured, 2 bad input, 3 no device or no Mitsuba.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from tqdm import tqdm

from oracle.cli.common import check_shader_dir, require, write_json
from oracle.cli.output_paths import check_output_folder
from oracle.verdicts.convergence.converge import ConvergeConfig, converge_scene, scene_settings
from oracle.verdicts.image.validate import corpus
from scenes.errors import InputError

JSON_NAME = "converge.json"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "converge",
        help="error against run time and spp: Vulkan (raw, denoised, Sobol/PCG) and Mitsuba",
        description=(
            "Render each scene's convergence data: the Vulkan pass (raw, OIDN-denoised, and with "
            "the PCG sampler) and Mitsuba at doubling sample counts, each with independent "
            "replicates, against a high-sample Mitsuba reference: MSE and relMSE with error "
            "bars, fitted log-log slopes, the bias floor, efficiency; equal-time images; the "
            "firefly clamp's bias against its threshold. Writes DIR/converge.json and EXRs."
        ),
    )
    p.add_argument("scenes", nargs="*", type=Path,
                   help="manifests or glTF files (default: the validate corpus)")
    p.add_argument("--shader-dir", type=Path, help="measure these shaders (default: built-in)")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe")
    p.add_argument("-o", "--output", type=Path, default=Path("reports/converge"),
                   help="output folder (default reports/converge)")
    p.add_argument("--quick", action="store_true",
                   help="the main job's size: the validate view, spp 1..32 with 64 down to "
                        "16 replicates per level, a 4096-spp reference")
    p.add_argument("--no-cache", action="store_true", help="render Mitsuba again")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    for path in args.scenes:
        if not path.is_file():
            raise InputError(path, "scene file not found")
    check_shader_dir(args.shader_dir)
    check_output_folder(args.output, "--output")
    require("mitsuba", "vpt converge")
    from vulkan_pt.renderer import open_context

    options = {"shader_dir": args.shader_dir, "device": args.device,
               "use_cache": not args.no_cache}
    config = ConvergeConfig.quick(**options) if args.quick else ConvergeConfig(**options)
    paths = list(args.scenes) or corpus()
    for path in paths:  # a broken scene is exit 2 before the device opens or anything is written
        scene_settings(path, config)
    context = open_context(args.device)
    args.output.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    results = []
    with tqdm(total=len(paths), desc="vpt converge", unit="scene", file=sys.stderr) as bar:
        for path in paths:
            r = converge_scene(path, config, args.output, context,
                               progress=lambda m: bar.set_postfix_str(m[:60]))
            results.append(r)
            bar.update(1)
            raw = r.curves["vulkan"].to_json()
            fit = raw["fit_relmse_time"]
            slope = f"{fit['slope']:+.2f}" if fit else "n/a"
            print(f"{r.name:20s} relMSE slope against time {slope}, bias floor "
                  f"{raw['bias_floor']['rel_bias2']:.2e}, {r.seconds:.1f} s", flush=True)
    write_json(args.output / JSON_NAME,
               {"config": config.to_json(), "quick": args.quick,
                "seconds": time.perf_counter() - start,
                "scenes": [r.to_json() for r in results]})
    print(f"vpt converge: {args.output / JSON_NAME}")
    return 0
