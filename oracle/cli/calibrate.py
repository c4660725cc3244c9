"""`vpt calibrate`: measure the image verdict's false-alarm rate A/A (Vulkan against Vulkan and
Mitsuba against Mitsuba, disjoint master seeds) and how uniform its p-values are.

Exit status: 0 when the p-values look right for every scene — the raw image and tile p-values
uniform, the scene's family p-values never anti-conservative (KS p above --ks-level) — 1
otherwise, 2 bad input. Pixel p-values are reported, not judged: with K replicates a pixel's
t is only approximately Student's (discrete and skewed pixel values), and the pixel level's
tail is what matters — its observed rate at 0.001 is printed with its interval.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from oracle.cli.common import add_executor_options, open_executor, require, write_json
from oracle.cli.output_paths import check_output_file
from oracle.stats.levels import LEVELS
from oracle.verdicts.image.calibrate import (
    Calibration,
    calibrate_scene,
    clopper_pearson,
    pairs_to_show,
)
from oracle.verdicts.image.validate import ValidateOptions, corpus
from scenes import load_scene
from scenes.errors import InputError

SUITE_TARGET = 1 / 200  # the suite false-alarm rate the calibration must be able to show


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "calibrate",
        help="A/A runs of the image verdict: measured false-alarm rate and p-value uniformity",
        description=(
            "Run the image verdict of `vpt validate` A/A on each scene: the renderer against "
            "itself with disjoint master seeds, PAIRS times, each judged by validate's "
            "sequential test. Reports each scene's false-alarm rate at its level with a 95 % "
            "Clopper-Pearson interval, the p-value histograms and KS tests of the scene, tile "
            "and pixel p-values, and the battery's rate (a battery run fails when any scene "
            "does), per renderer and pooled, with the runs an interval at or below 1/200 needs."
        ),
    )
    p.add_argument("scenes", nargs="*", type=Path, help="manifests (default: the CI corpus)")
    p.add_argument("--pairs", type=int, default=20, help="A/A comparisons per scene (default 20)")
    p.add_argument("--renderer", choices=("vulkan", "mitsuba", "both"), default="both")
    p.add_argument("--scale", type=float, default=1.0,
                   help="multiplies both sides' spp of the validate budget (default 1)")
    p.add_argument("--alpha", type=float, default=LEVELS["image"].alpha,
                   help="the suite level whose scene shares are calibrated "
                        f"({LEVELS['image'].alpha})")
    p.add_argument("--seed", type=int, default=0, help="calibration master seed offset")
    p.add_argument("--ks-level", type=float, default=LEVELS["calibration_ks"].alpha,
                   help="uniformity is rejected below this KS p-value (default "
                        f"{LEVELS['calibration_ks'].alpha})")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe",
                   help="the pass's device (gpu: the reference on Mitsuba's CUDA variant unless "
                        "$VPT_MITSUBA_VARIANT names another)")
    p.add_argument("--json", type=Path, help="write all p-values and figures")
    add_executor_options(p)
    p.set_defaults(handler=run)


def _line(c: Calibration) -> str:
    d = c.to_json()
    lo, hi = d["false_alarm_ci95"]
    tile, pix = d["tile_uniformity"], d["pixel_uniformity"]
    tail = pix["tails"]["0.001"] if pix["n"] else {"observed": 0.0, "ci95": (0.0, 1.0)}
    return (f"{c.scene:20s} {c.renderer:8s} false alarms {c.false_alarms}/{d['pairs']} "
            f"[{lo:.3f}, {hi:.3f}] at {c.alpha:.2g}; KS p: image "
            f"{d['image_uniformity']['ks_p']:.3g}, tile {tile['ks_p']:.3g} (n {tile['n']}), "
            f"scene (one-sided) {d['scene_uniformity']['ks_p']:.3g}; pixel p<=0.001: "
            f"{tail['observed']:.4f} [{tail['ci95'][0]:.4f}, {tail['ci95'][1]:.4f}]")


def run(args: argparse.Namespace) -> int:
    if not 2 <= args.pairs <= 10_000:
        raise InputError(None, f"--pairs {args.pairs}: must be in [2, 10000]")
    if not 0.01 <= args.scale <= 100:
        raise InputError(None, f"--scale {args.scale}: must be in [0.01, 100]")
    if not 0.0 < args.alpha < 0.5:
        raise InputError(None, f"--alpha {args.alpha}: must be in (0, 0.5)")
    if not 0 <= args.seed < 2**16:
        raise InputError(None, f"--seed {args.seed}: must be in [0, 65535]")
    if args.json is not None:
        check_output_file(args.json, "--json")
    for path in args.scenes:
        load_scene(path)
    require("mitsuba", "vpt calibrate")
    from vulkan_pt.renderer import open_context

    paths = list(args.scenes) or corpus()
    renderers = ("vulkan", "mitsuba") if args.renderer == "both" else (args.renderer,)
    opts = ValidateOptions(alpha=args.alpha, master_seed=args.seed, scale=args.scale,
                           use_cache=False, device=args.device)
    context = open_context(args.device)
    opts.executor = open_executor(args, context, args.device)
    start = time.perf_counter()
    results: list[Calibration] = []
    for path in paths:
        for renderer in renderers:
            c = calibrate_scene(path, renderer, args.pairs, opts, context, len(paths),
                                progress=lambda m: print(f"  {m}", file=sys.stderr, flush=True))
            results.append(c)
            print(_line(c), flush=True)
    battery = {}
    for renderer in renderers:
        runs = [c for c in results if c.renderer == renderer]
        fails = sum(any(c.rejected[i] for c in runs) for i in range(args.pairs))
        battery[renderer] = {"runs": args.pairs, "false_alarms": fails,
                             "ci95": clopper_pearson(fails, args.pairs)}
        lo, hi = battery[renderer]["ci95"]
        print(f"battery ({renderer}, {len(runs)} scenes at suite level {args.alpha:g}): "
              f"{fails}/{args.pairs} runs with a false alarm [{lo:.3f}, {hi:.3f}]")
    # Each renderer's A/A battery run is one draw of the suite's false-alarm event: pooled,
    # they bound the suite's rate; the interval shows <= 1/200 only with enough runs.
    runs = sum(b["runs"] for b in battery.values())
    fails = sum(b["false_alarms"] for b in battery.values())
    needed = pairs_to_show(SUITE_TARGET, fails)
    battery["pooled"] = {"runs": runs, "false_alarms": fails, "ci95": clopper_pearson(fails, runs),
                         "target": SUITE_TARGET, "runs_needed_for_target": needed}
    lo, hi = battery["pooled"]["ci95"]
    print(f"battery (pooled): {fails}/{runs} runs with a false alarm [{lo:.4f}, {hi:.4f}]; "
          f"{'shows' if hi <= SUITE_TARGET else 'cannot yet show'} <= 1/200 "
          f"({needed} runs would, at {fails} false alarm(s))")
    non_uniform = [c for c in results if min(c.to_json()[f"{k}_uniformity"]["ks_p"]
                                              for k in ("image", "tile", "scene")) < args.ks_level]
    seconds = time.perf_counter() - start
    print(f"{len(results) - len(non_uniform)} of {len(results)} calibrations look uniform "
          f"(KS p >= {args.ks_level:g}) in {seconds:.0f} s")
    if args.json is not None:
        write_json(args.json, {"alpha": args.alpha, "pairs": args.pairs, "scale": args.scale,
                               "seconds": seconds, "battery": battery,
                               "calibrations": [c.to_json() for c in results]})
    return 1 if non_uniform else 0
