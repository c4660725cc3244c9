"""`vpt references`: the Mitsuba references `vpt validate` needs, rendered once into the cache.

``--build`` renders every reference request of the validate corpus (or of the scenes named) at
its CI budget into ``$VPT_CACHE_DIR/reference`` (default ``~/.cache/vpt/reference``), each with
a progress bar, skipping those already there: per scene the weight pilot's (4 replicates at a
quarter of the reference spp, the pilot's seeds) and the test's (K replicates at the reference
spp). The requests are worked out by the functions validate's plan uses and the entries are
keyed by what they render (reference.ground_truth.cache_key), so a later `vpt validate` of
those scenes at the same seed and device renders nothing on the Mitsuba side. ``--list`` shows
which are cached. The cache is a folder of content-addressed files: copy it between machines
of one kind, or point ``$VPT_CACHE_DIR`` at a shared one (CI runs).

Exit status: 0 done, 2 bad input, 130 interrupted (the references built so far are kept).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

from oracle.cli.common import require
from oracle.verdicts.image.jobs import Bars
from oracle.verdicts.image.validate import (
    WEIGHT_PILOT_REPLICATES,
    ValidateOptions,
    budget_sides,
    corpus,
    init_reference,
    pilot_seed,
    pilot_settings,
    scene_budget,
)
from scenes.errors import InputError
from scenes.model import Scene
from scenes.settings import MAX_SEED, RenderSettings


@dataclass(frozen=True)
class Request:
    """One Mitsuba request validate makes of a scene: its pilot's or its test's reference."""

    scene: str
    path: Path
    kind: str  # "pilot" or "reference"
    model: Scene
    settings: RenderSettings
    replicates: int

    def describe(self) -> str:
        s = self.settings
        return (f"{self.scene:20s} {self.kind:9s} {self.replicates:2d} x {s.spp:4d} spp at "
                f"{s.width}x{s.height}")


def scene_requests(path: Path, opts: ValidateOptions) -> list[Request]:
    """The scene's Mitsuba requests in the order validate makes them (plan_scene's pilot, then
    start_scene's reference), at the manifest's budget."""
    scene, manifest, budget, settings = scene_budget(path, opts)
    _, mitsuba = budget_sides(budget, settings, opts)
    name = manifest.name if manifest else Path(path).stem
    return [Request(name, Path(path), "pilot", scene,
                    pilot_settings(mitsuba, pilot_seed(opts)), WEIGHT_PILOT_REPLICATES),
            Request(name, Path(path), "reference", scene, mitsuba,
                    budget.reference_replicates)]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "references",
        help="render the Mitsuba references vpt validate needs into the cache, once",
        description=(
            "Every Mitsuba reference `vpt validate` needs for the corpus (or the scenes "
            "named) at its CI budget, each scene's pilot and test reference: --build renders "
            "those not yet in $VPT_CACHE_DIR/reference (default ~/.cache/vpt/reference) with "
            "a progress bar each, --list shows which are cached. A validate run afterwards "
            "renders only the engine under test's side."),
    )
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--build", action="store_true",
                      help="render the missing references into the cache")
    what.add_argument("--list", action="store_true", help="show which references are cached")
    p.add_argument("scenes", nargs="*", type=Path,
                   help="manifests or glTF files (default: the CI corpus, every manifest whose "
                        "'tests' names 'validate')")
    p.add_argument("--seed", type=int, default=1,
                   help="the master seed of the validate runs they are for (vpt validate "
                        "--seed; default 1, CI's)")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe",
                   help="the device of the validate runs they are for: gpu renders with "
                        "Mitsuba's CUDA variant, as `vpt validate --device gpu` does")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bars on stderr (they show only on a terminal anyway)")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    if not 0 <= args.seed <= MAX_SEED:
        raise InputError(None, f"--seed {args.seed}: must be in [0, 2^{MAX_SEED.bit_length()})")
    for path in args.scenes:
        if not path.is_file():
            raise InputError(path, "scene file not found")
    require("mitsuba", "vpt references")
    from reference.ground_truth import default_cache_dir, reference_cache_lookup, render_reference

    opts = ValidateOptions(master_seed=args.seed, device=args.device)
    paths = list(args.scenes) or corpus()
    requests = [r for path in paths for r in scene_requests(path, opts)]
    init_reference(args.device)  # the variant validate renders with on this device
    where = default_cache_dir()
    print(f"vpt references: {len(paths)} scene(s), {len(requests)} reference(s) in {where}",
          flush=True)
    bars = Bars(disable=True if args.no_progress else None, scenes=len(paths))
    built, cached, start = 0, 0, time.perf_counter()
    for r in requests:
        key, hit = reference_cache_lookup(r.model, r.settings, r.replicates)
        if hit is not None:
            cached += 1
            print(f"cached  {r.describe()}  {key[:12]}", flush=True)
            continue
        if args.list:
            print(f"missing {r.describe()}", flush=True)
            continue
        t0 = time.perf_counter()
        with bars.counting(f"{bars.label(r.scene)} mitsuba {r.kind}", r.replicates) as tell:
            render_reference(r.model, r.settings, r.replicates, progress=tell)
        built += 1
        print(f"built   {r.describe()}  {key[:12]}  {time.perf_counter() - t0:.1f} s",
              flush=True)
    if args.list:
        print(f"{cached} of {len(requests)} reference(s) cached in {where}")
    else:
        print(f"built {built} reference(s) in {time.perf_counter() - start:.1f} s; "
              f"{cached} already cached in {where}")
    return 0
