"""A / B of Vulkan pass configurations on one scene, interleaved in one process: the tool behind
docs/performance.md's before / after figures.

    python -m oracle.bench.ab default --size 256 --spp 8 --rounds 3 \\
        primitive_order=morton primitive_order=median

Each VARIANT is ``field=value[,field=value]`` of PassOptions (``-``: the defaults); clamp off
always. Every variant renders one replicate per round (the same seed within a round), in turn,
so a busy neighbour on the machine weighs on all of them alike. Figures only.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import replace
from pathlib import Path

from oracle.bench.compare import scene_path
from oracle.bench.worker import WorkerSpec, scene_settings
from vulkan_pt.renderer import PassOptions, Renderer


def pass_options(variant: str) -> PassOptions:
    fields = {f.name: f.type for f in dataclasses.fields(PassOptions)}
    kw: dict[str, object] = {}
    for item in ([] if variant == "-" else variant.split(",")):
        key, _, text = item.partition("=")
        if key not in fields:
            raise SystemExit(f"{key!r} is not a PassOptions field ({', '.join(fields)})")
        value: object = text
        if text in ("True", "False"):
            value = text == "True"
        elif text.isdigit():
            value = int(text)
        elif key == "shader_dir":
            value = Path(text)
        kw[key] = value
    return PassOptions(max_clamp=0.0, **kw)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m oracle.bench.ab",
                                description=__doc__.split("\n")[0])
    p.add_argument("scene", help="a corpus name or a manifest / glTF path")
    p.add_argument("variants", nargs="+", help="field=value[,field=value] of PassOptions, or -")
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--spp", type=int, default=8)
    p.add_argument("--rounds", type=int, default=3)
    args = p.parse_args(argv)
    spec = WorkerSpec(side="vulkan", scene=str(scene_path(args.scene)), size=args.size,
                      spp=args.spp, out="")
    scene, settings = scene_settings(spec)
    renderers, context = [], None
    for v in args.variants:
        r = Renderer(scene, settings, pass_options(v), context=context)
        context = r.context
        r.render(2)  # pipeline creation and first-frame costs out of the rounds
        renderers.append(r)
    rates: dict[str, list[tuple[float, float]]] = {v: [] for v in args.variants}
    for k in range(args.rounds):
        for v, r in zip(args.variants, renderers, strict=True):
            r.apply_settings(replace(settings, seed=100 + k))
            s = r.render(settings.spp)
            rates[v].append((s.paths / s.seconds / 1e6, s.rays / s.seconds / 1e6))
    for v in args.variants:
        paths = [a for a, _ in rates[v]]
        rays = sum(b for _, b in rates[v]) / len(paths)
        print(f"{Path(args.scene).stem:10s} {v:40s} Mpaths/s "
              + " ".join(f"{x:.3f}" for x in paths)
              + f"  mean {sum(paths) / len(paths):.3f}  Mrays/s {rays:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
