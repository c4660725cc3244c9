"""`vpt validate --compare-devices A,B`: the same pass on two Vulkan devices, a Welch A/B per
scene with validate's statistics (oracle/verdicts/image/cross_device.py); a table per scene
(p-value,
estimated and detectable relative difference) and JSON.

Exit status: 0 every scene agrees, 1 a difference was found, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

from oracle.cli.common import open_executor, write_json
from oracle.verdicts.image.validate import ValidateOptions

DEVICES = ("lavapipe", "gpu")  # PassOptions.device, as --device names them
EXIT_DIFFERENT = 1
NOT_WITH = ("maps", "junit", "target_mdb", "fail_fast", "budget")


def device_pair(text: str) -> tuple[str, str]:
    """'lavapipe,gpu' -> ('lavapipe', 'gpu')."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2 or any(p not in DEVICES for p in parts):
        raise argparse.ArgumentTypeError(
            f"{text!r}: want two devices A,B of {', '.join(DEVICES)} (e.g. lavapipe,gpu)")
    return parts[0], parts[1]


def add_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--compare-devices", type=device_pair, metavar="A,B",
                   help="instead of Mitsuba, judge the pass on device A against the pass on "
                        f"device B ({', '.join(DEVICES)}): a Welch A/B per scene with the "
                        "validate statistics; exit 1 when a scene's expected images differ")


def _line(r) -> str:
    v = r.verdict
    return (f"{'SAME' if r.passed else 'DIFF'} {r.name:20s} {r.devices[0]} vs {r.devices[1]}  "
            f"p = {v.p_value:9.3g} (alpha {r.alpha:.2g})  difference "
            f"{100 * v.rel_bias:+7.3f} % [{100 * v.rel_bias_ci[0]:+.3f}, "
            f"{100 * v.rel_bias_ci[1]:+.3f}]  detectable {100 * v.rel_mdb_image:.2f} %  "
            f"look {len(r.sequential.looks)}/{len(r.sequential.planned)}")


def run(args: argparse.Namespace, paths: list[Path], alpha: float,
        opts: ValidateOptions) -> int:
    from oracle.verdicts.image.cross_device import compare_devices
    from scenes.errors import InputError
    from vulkan_pt.renderer import open_context

    given = [f"--{n.replace('_', '-')}" for n in NOT_WITH if getattr(args, n, None)]
    if given:
        raise InputError(None, f"--compare-devices: {', '.join(given)} do(es) not apply")
    a, b = args.compare_devices
    contexts = {d: open_context(d) for d in dict.fromkeys((a, b))}
    opts.executor = open_executor(args, contexts[a], "gpu" if "gpu" in (a, b) else a)
    side = opts.engine_config()
    side_a, side_b = replace(side, device=a), replace(side, device=b)
    print(f"vpt validate --compare-devices {a},{b}: {len(paths)} scene(s), suite level "
          f"{opts.alpha:g} (Šidák: {alpha:.3g} per scene)", flush=True)
    start = time.perf_counter()
    reports = []
    for r in compare_devices(paths, alpha, opts, contexts, side_a, side_b,
                             progress=lambda m: print(f"  {m}", file=sys.stderr, flush=True)):
        reports.append(r)
        print(_line(r), flush=True)
    seconds = time.perf_counter() - start
    failed = [r for r in reports if not r.passed]
    print(f"{len(reports) - len(failed)} of {len(reports)} scene(s) agree across {a} and {b} "
          f"in {seconds:.1f} s")
    if args.json is not None:
        write_json(args.json, {"compare_devices": [a, b], "alpha": opts.alpha,
                               "scene_alpha": alpha, "seed": opts.master_seed,
                               "seconds": seconds, "passed": not failed,
                               "scenes": [r.to_json() for r in reports]})
    return EXIT_DIFFERENT if failed else 0
