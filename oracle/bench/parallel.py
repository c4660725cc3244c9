"""Both renderers at once, one core each, against one after the other on both cores: the wall
time of K Vulkan and K Mitsuba replicates (what a `vpt validate` scene renders), measured with
the benchmark's workers. lavapipe scales only about 1.3x from one thread to two
(docs/performance.md), so splitting the cores between the two renderers may beat sharing them
in turn.

    python -m oracle.bench.parallel cornell --size 64 --spp 64 --replicates 4 --rounds 2

Figures only; the machine should be otherwise idle for them to mean anything.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from engines.replicates import replicate_seeds
from oracle.bench.compare import MASTER_SEED, Worker, scene_path
from oracle.bench.worker import WorkerSpec


def _seeds(renderer: str, r: int, k: int) -> list[int]:
    return replicate_seeds(MASTER_SEED + 64 + r, k, renderer)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m oracle.bench.parallel",
                                description=__doc__.split("\n")[0])
    p.add_argument("scene")
    p.add_argument("--size", type=int, default=64)
    p.add_argument("--spp", type=int, default=64)
    p.add_argument("--replicates", type=int, default=4)
    p.add_argument("--rounds", type=int, default=2)
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="vpt-parallel-") as tmp:
        base = WorkerSpec(side="vulkan", scene=str(scene_path(args.scene)), size=args.size,
                          spp=args.spp, out=tmp)
        workers = {}
        for name, spec in (("vk2", base), ("mi2", replace(base, side="mitsuba")),
                           ("vk1", replace(base, threads=1)),
                           ("mi1", replace(base, side="mitsuba", threads=1))):
            folder = Path(tmp) / name
            folder.mkdir()
            workers[name] = Worker(replace(spec, out=str(folder)), folder)
        try:
            for r in range(args.rounds):
                t0 = time.perf_counter()
                vk2 = workers["vk2"].request(cmd="measure", tag=f"s{r}",
                                             seeds=_seeds("vulkan", r, args.replicates))
                mi2 = workers["mi2"].request(cmd="measure", tag=f"s{r}",
                                             seeds=_seeds("mitsuba", r, args.replicates))
                sequential = time.perf_counter() - t0
                t0 = time.perf_counter()
                workers["vk1"].send(cmd="measure", seeds=_seeds("vulkan", r, args.replicates),
                                    tag=f"p{r}")
                workers["mi1"].send(cmd="measure", seeds=_seeds("mitsuba", r, args.replicates),
                                    tag=f"p{r}")
                vk1 = workers["vk1"].receive()
                mi1 = workers["mi1"].receive()
                parallel = time.perf_counter() - t0
                busy = {k: sum(x["seconds"] for x in v["replicates"])
                        for k, v in (("vk2", vk2), ("mi2", mi2), ("vk1", vk1), ("mi1", mi1))}
                print(f"round {r + 1}: one after the other on 2 threads {sequential:.2f} s "
                      f"(Vulkan {busy['vk2']:.2f}, Mitsuba {busy['mi2']:.2f}), side by side on "
                      f"1 thread each {parallel:.2f} s (Vulkan {busy['vk1']:.2f}, Mitsuba "
                      f"{busy['mi1']:.2f}), ratio {sequential / parallel:.2f}")
        finally:
            for w in workers.values():
                w.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
