"""`vpt chi2`: the BRDF sampling chi-square grid on the GLSL itself (lavapipe compute kernels),
the same code as the shader battery and its CI tests (oracle/shader_checks/chi2_grid.py).

With no filter it runs the whole grid. The Šidák correction always spans the whole grid (185
points at the family level of `vpt levels`' chi2_grid row, unless --alpha), so a filtered run
judges its points exactly as the full run would. Exit status 1 if any point fails; its
observed / expected / difference tables go to --dump-dir (and those of the --keep-tables
points, passing or not).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from oracle.cli.common import check_shader_dir
from oracle.cli.limits import MAX_CHI2_SAMPLES, MIN_CHI2_SAMPLES, check_int
from oracle.cli.output_paths import check_output_file, check_output_folder
from oracle.shader_checks.chi2_grid import (
    COLOURS,
    GridConfig,
    PointResult,
    full_grid,
    run_grid,
    select,
)
from oracle.stats.levels import LEVELS
from scenes.errors import InputError
from vpt_common.atomic_write import write_text_atomic


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "chi2",
        help="chi-square tests of the GLSL BRDF samplers against their pdfs",
        description="Chi-square of GLSL BRDF direction sampling (diffuse, specular and the "
        "combined multi-lobe sampler) against the GLSL pdfs, over roughness x incidence x "
        "material, on lavapipe.",
    )
    p.add_argument("--lobe", choices=("diffuse", "specular", "combined"))
    p.add_argument("--roughness", type=float, help="only this grid roughness")
    p.add_argument("--theta", type=float, help="only this incidence angle (degrees)")
    p.add_argument("--metallic", type=float, help="only this metallic (combined lobe)")
    p.add_argument("--colour", choices=tuple(COLOURS),
                   help="only this base colour (combined lobe)")
    p.add_argument("--samples", type=int, default=GridConfig.samples,
                   help=f"samples per point (default {GridConfig.samples})")
    p.add_argument("--alpha", type=float, default=LEVELS["chi2_grid"].alpha,
                   help="family-wise significance level over the whole grid (default "
                        f"{LEVELS['chi2_grid'].alpha})")
    p.add_argument("--json", type=Path, help="write one record per test point")
    p.add_argument("--dump-dir", type=Path, default=Path("chi2_failures"),
                   help="where failing points' tables go (default ./chi2_failures)")
    p.add_argument("--keep-tables", nargs="+", default=[], metavar="KEY",
                   help="also write the tables of these points (keys as printed, e.g. "
                        "'specular,theta=60,r=0.5'), passing or not")
    p.add_argument("--shader-dir", type=Path, help="shader directory (default: the built-in)")
    p.set_defaults(handler=run)


def _line(r: PointResult) -> str:
    verdict = "ok  " if r.passed else "FAIL"
    extra = f"  tables: {r.dump}" if r.dump else ""
    notes = f"  ({'; '.join(r.notes)})" if r.notes else ""
    return (f"{verdict} {r.point.key:42s} p = {r.p_value:9.3g}  statistic {r.statistic:9.1f}  "
            f"dof {r.dof:5d}  {r.seconds:5.2f} s{notes}{extra}")


def check_options(args: argparse.Namespace) -> None:
    """Before the device opens: counts, levels, filters and paths."""
    check_int("--samples", args.samples, MIN_CHI2_SAMPLES, MAX_CHI2_SAMPLES)
    if not (math.isfinite(args.alpha) and 0.0 < args.alpha < 1.0):
        raise InputError(None, f"--alpha {args.alpha} must be in (0, 1)")
    for option in ("roughness", "theta", "metallic"):
        value = getattr(args, option)
        if value is not None and not math.isfinite(value):
            raise InputError(None, f"--{option} {value} must be finite")
    check_shader_dir(args.shader_dir)
    if args.json is not None:
        check_output_file(args.json, "--json")
    check_output_folder(args.dump_dir, "--dump-dir")


def run(args: argparse.Namespace) -> int:
    from vulkan_pt.harness.kernels import BrdfKernels
    from vulkan_pt.renderer import open_context

    check_options(args)
    grid = full_grid()
    points = select(grid, args.lobe, args.roughness, args.theta, args.metallic, args.colour)
    if not points:
        filters = {k: getattr(args, k) for k in ("lobe", "roughness", "theta", "metallic",
                                                 "colour")}
        chosen = ", ".join(f"--{k} {v}" for k, v in filters.items() if v is not None)
        raise InputError(None, f"no grid point matches {chosen}")
    unknown = set(args.keep_tables) - {p.key for p in grid}
    if unknown:
        raise InputError(None, f"--keep-tables: no grid point {', '.join(sorted(unknown))}")
    config = GridConfig(samples=args.samples, alpha=args.alpha, n_tests=len(grid),
                        dump_dir=args.dump_dir, keep_tables=frozenset(args.keep_tables))
    ctx = open_context("lavapipe")
    kernels = BrdfKernels(ctx, args.shader_dir)
    results = run_grid(kernels, points, config, progress=lambda r: print(_line(r), flush=True))
    failed = [r for r in results if not r.passed]
    print(f"{len(results) - len(failed)} of {len(results)} points passed at the per-point level "
          f"{results[0].level:.3g} (Šidák over {len(grid)} points, family level {args.alpha})")
    if args.json is not None:
        write_text_atomic(args.json, json.dumps([r.record() for r in results], indent=1) + "\n")
    return 1 if failed else 0
