"""`vpt chi2`: the BRDF sampling chi-square grid on the GLSL itself (lavapipe compute kernels),
the same code as tests/vulkan_pt/shader_stats (oracle/shader_checks/chi2_grid.py).

With no filter it runs the whole grid. The Šidák correction always spans the whole grid (185
points at family level 0.01, unless --alpha), so a filtered run judges its points exactly as
the full run would. Exit status 1 if any point fails; its observed / expected / difference
tables go to --dump-dir.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from oracle.shader_checks.chi2_grid import (
    ALPHA,
    GridConfig,
    PointResult,
    full_grid,
    run_grid,
    select,
)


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
    p.add_argument("--samples", type=int, default=GridConfig.samples,
                   help=f"samples per point (default {GridConfig.samples})")
    p.add_argument("--alpha", type=float, default=ALPHA,
                   help=f"family-wise significance level over the whole grid (default {ALPHA})")
    p.add_argument("--json", type=Path, help="write one record per test point")
    p.add_argument("--dump-dir", type=Path, default=Path("chi2_failures"),
                   help="where failing points' tables go (default ./chi2_failures)")
    p.add_argument("--shader-dir", type=Path, help="shader directory (default: the built-in)")
    p.set_defaults(handler=run)


def _line(r: PointResult) -> str:
    verdict = "ok  " if r.passed else "FAIL"
    extra = f"  tables: {r.dump}" if r.dump else ""
    notes = f"  ({'; '.join(r.notes)})" if r.notes else ""
    return (f"{verdict} {r.point.key:42s} p = {r.p_value:9.3g}  statistic {r.statistic:9.1f}  "
            f"dof {r.dof:5d}  {r.seconds:5.2f} s{notes}{extra}")


def run(args: argparse.Namespace) -> int:
    from vulkan_pt.harness.kernels import BrdfKernels
    from vulkan_pt.renderer import open_context

    grid = full_grid()
    points = select(grid, args.lobe, args.roughness, args.theta, args.metallic)
    if not points:
        print("vpt chi2: no grid point matches the filters", file=sys.stderr)
        return 2
    config = GridConfig(samples=args.samples, alpha=args.alpha, n_tests=len(grid),
                        dump_dir=args.dump_dir)
    ctx = open_context("lavapipe")
    kernels = BrdfKernels(ctx, args.shader_dir)
    results = run_grid(kernels, points, config, progress=lambda r: print(_line(r), flush=True))
    failed = [r for r in results if not r.passed]
    print(f"{len(results) - len(failed)} of {len(results)} points passed at the per-point level "
          f"{results[0].level:.3g} (Šidák over {len(grid)} points, family level {args.alpha})")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps([r.record() for r in results], indent=1) + "\n")
    return 1 if failed else 0
