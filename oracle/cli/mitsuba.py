"""`vpt export` and `vpt reference`: the Mitsuba side's two commands. Both are always listed;
without the mitsuba package they say so (exit 3) instead of vanishing from the CLI."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from oracle.cli.common import add_scene_options, require, resolve, write_json
from oracle.cli.limits import MAX_REPLICATES, MIN_REPLICATES, check_int, check_replicates
from oracle.cli.output_paths import check_output_file, check_output_folder
from oracle.executor.provenance import exr_attributes
from oracle.imageio import write_exr
from scenes.settings import DEFAULT_SPP


def register(subparsers: argparse._SubParsersAction) -> None:
    exp = subparsers.add_parser(
        "export",
        help="export a scene to a Mitsuba 3 XML file (stock plugins, PLY, EXR)",
        description=(
            "Write SCENE as a Mitsuba 3 XML file with binary PLY meshes and EXR textures that "
            "opens in stock Mitsuba. Stock Mitsuba has no glTF BRDF, so materials are "
            "approximated with `principled` (the XML says so); the reference itself uses the "
            "gltf_pbr plugin (vpt reference)."
        ),
    )
    add_scene_options(exp, seed_help="the seed of the one render the XML describes (its "
                      "sampler's seed; default 0)")
    exp.add_argument("-o", "--output", type=Path, required=True, help="output directory")
    exp.set_defaults(handler=run_export)

    ref = subparsers.add_parser(
        "reference",
        help="render a Mitsuba 3 ground-truth reference (K replicates, cached)",
        description=(
            "Render SCENE with Mitsuba 3 and the gltf_pbr plugin as K independent replicates: "
            "the EXR holds the mean (RGB) and the variance of the mean (variance_of_mean.R/G/B)."
            " Results are cached under $VPT_CACHE_DIR/reference (default ~/.cache/vpt)."
        ),
    )
    add_scene_options(ref, seed_help="master seed of the K replicates: replicate k renders "
                      "with Mitsuba seed (SEED * 1000003 + k) mod 2^32 (default 0)")
    ref.add_argument(
        "--spp", type=int,
        help=f"samples per pixel per replicate (default: manifest, else {DEFAULT_SPP})",
    )
    ref.add_argument(
        "--replicates", type=int, default=4, help="independent replicates K >= 2 (default 4)"
    )
    ref.add_argument("-o", "--output", type=Path, help="output EXR (mean + variance channels)")
    ref.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    ref.add_argument("--json", type=Path, help="write spp, replicates, timings, NaN counts")
    ref.set_defaults(handler=run_reference)


def run_export(args: argparse.Namespace) -> int:
    require("mitsuba", "vpt export")
    from reference.xml_export import export_xml

    loaded = resolve(args)
    check_output_folder(args.output, "-o/--output")
    path = export_xml(loaded.scene, loaded.settings, args.output)
    print(f"wrote {path}")
    return 0


def run_reference(args: argparse.Namespace) -> int:
    require("mitsuba", "vpt reference")
    from reference.ground_truth import render_reference

    check_int("--replicates", args.replicates, MIN_REPLICATES, MAX_REPLICATES)
    loaded = resolve(args, args.spp)
    check_replicates(args.replicates, loaded.settings.width, loaded.settings.height)
    if args.output is not None:
        check_output_file(args.output, "-o/--output", suffix=".exr")
    if args.json is not None:
        check_output_file(args.json, "--json")
    result = render_reference(
        loaded.scene, loaded.settings, replicates=args.replicates, use_cache=not args.no_cache
    )
    summary = result.summary()
    summary["scene"] = str(args.scene)
    if args.output is not None:
        _write_exr(args.output, result, loaded.scene)
        summary["output"] = str(args.output)
    if args.json is not None:
        write_json(args.json, summary)
    bad = sum(result.nonfinite_pixels)
    print(
        f"reference {args.scene}: {result.replicates} x {result.spp} spp, "
        f"{'cache hit' if result.info['cache_hit'] else f'{sum(result.seconds):.2f} s'}, "
        f"{result.info['variant']}, {bad} non-finite pixel(s)"
    )
    return 0


def _write_exr(path: Path, result, scene) -> None:
    header = exr_attributes(
        kind="mitsuba-reference",
        scene=str(scene.source) if scene.source else "",
        variant=result.info["variant"],
        mitsuba_version=result.info["mitsuba_version"],
        spp_per_replicate=str(result.spp),
        replicates=str(result.replicates),
        seeds=",".join(str(s) for s in result.seeds),
        settings=json.dumps(result.info["settings"], sort_keys=True),
        cache_key=result.info["cache_key"],
        nonfinite_pixels=",".join(str(n) for n in result.nonfinite_pixels),
    )
    write_exr(
        Path(path),
        result.mean,
        header=header,
        extra_channels={"variance_of_mean": result.variance_of_mean},
    )
