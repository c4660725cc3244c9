"""One renderer of the benchmark in its own process, so that its peak memory (ru_maxrss) and its
one-time costs are its own: ``python -m oracle.bench.worker SPEC.json``.

The parent (oracle.bench.compare) writes a JSON request per line on the worker's stdin and reads
one JSON reply per line from the descriptor the worker was started with as stdout; everything
else the renderers print (drjit, lavapipe, tqdm) goes to stderr, so the protocol stays clean.

Requests: ``{"cmd": "measure", "seeds": [...], "tag": T}`` renders one replicate per seed at
the spec's spp and saves the images to ``{out}/{T}.npy``; ``{"cmd": "exit"}`` replies with the
peak resident memory and ends.
"""

from __future__ import annotations

import json
import os
import resource
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from scenes import load_scene
from scenes.model import Scene
from scenes.settings import RenderSettings, resolve_settings

SIDES = ("vulkan", "baseline", "bare", "mitsuba")


@dataclass(frozen=True)
class WorkerSpec:
    side: str  # "vulkan" (the path tracer), "baseline" (its configuration before the speed
    # work: Morton order, aux writes), "bare" (bare traversal), "mitsuba"
    scene: str
    size: int
    spp: int
    out: str  # folder for the replicate images
    device: str = "lavapipe"
    mitsuba_variant: str = "llvm_ad_rgb"
    shader_dir: str | None = None  # the Vulkan stages (the bare side: its staged folder)
    aux: bool = False  # the aux albedo / normal writes (replicates never read them)
    primitive_order: str = "median"  # PassOptions.primitive_order
    threads: int | None = None  # renderer threads (LP_NUM_THREADS / drjit); None: all cores

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def peak_rss_bytes() -> int:
    """This process's peak resident set size: VmHWM of /proc/self/status (KiB). Not ru_maxrss,
    which Linux carries over from the parent across fork + execve (every worker would report at
    least the parent's size); ru_maxrss where /proc is missing."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def scene_settings(spec: WorkerSpec) -> tuple[Scene, RenderSettings]:
    scene, manifest = load_scene(Path(spec.scene))
    return scene, resolve_settings(manifest, width=spec.size, height=spec.size, spp=spec.spp,
                                   subject=spec.scene)


class VulkanSide:
    """The pass (or its bare-traversal variant) with a fixed scene; a new seed resets it."""

    def __init__(self, spec: WorkerSpec) -> None:
        from vulkan_pt.renderer import PassOptions, Renderer

        self.scene, self.settings = scene_settings(spec)
        if spec.threads is not None:  # lavapipe reads it when the device is created
            os.environ["LP_NUM_THREADS"] = str(spec.threads)
        options = PassOptions(max_clamp=0.0, device=spec.device, aux=spec.aux,
                              primitive_order=spec.primitive_order,
                              shader_dir=Path(spec.shader_dir) if spec.shader_dir else None)
        t0 = time.perf_counter()
        self.r = Renderer(self.scene, self.settings, options)
        built = time.perf_counter() - t0
        t0 = time.perf_counter()
        self.r.render(1)  # creates the pipeline (lavapipe compiles the stages here)
        first = time.perf_counter() - t0
        steady = self.r.render(1).seconds
        pipeline = self.r.pipeline_seconds
        self.one_time = {
            "shader_compile_s": self.r.shader_seconds,
            "scene_upload_s": self.r.upload_seconds,
            "blas_build_s": float(self.r.device_scene.blas_build_seconds),
            "blas_order_s": float(self.r.device_scene.blas_order_seconds),
            "pipeline_creation_s": pipeline,
            "pass_setup_s": max(0.0, built - self.r.shader_seconds - self.r.upload_seconds),
            "first_frame_overhead_s": max(0.0, first - steady - pipeline),
        }
        self.info = {**self.r.device_info(), "triangles": int(self.r.device_scene.triangle_count),
                     "features": self.r.pipeline_info()["features"]}

    def replicate(self, seed: int) -> tuple[np.ndarray, dict[str, float]]:
        self.r.apply_settings(replace(self.settings, seed=seed))  # a new seed resets
        stats = self.r.render(self.settings.spp)
        return self.r.accumulation(), {"seconds": stats.seconds, "paths": stats.paths,
                                       "rays": stats.rays}


class MitsubaSide:
    """The exported scene loaded once; the JIT compiled by two throwaway renders."""

    def __init__(self, spec: WorkerSpec) -> None:
        from reference.mitsuba_env import init_mitsuba

        self.scene, self.settings = scene_settings(spec)
        self.variant = init_mitsuba(spec.mitsuba_variant)
        import drjit as dr
        import mitsuba as mi

        if spec.threads is not None:
            dr.set_thread_count(spec.threads)

        from reference.exporter import export_dict

        t0 = time.perf_counter()
        self.mi_scene = mi.load_dict(export_dict(self.scene, self.settings))
        loaded = time.perf_counter() - t0
        times = []
        for seed in (0xFFFF0000, 0xFFFF0001):
            t0 = time.perf_counter()
            np.asarray(mi.render(self.mi_scene, seed=seed, spp=self.settings.spp))
            times.append(time.perf_counter() - t0)
        self.one_time = {"export_and_load_s": loaded,
                         "jit_first_render_s": max(0.0, times[0] - times[1])}
        self.info = {"variant": self.variant, "mitsuba_version": mi.__version__}

    def replicate(self, seed: int) -> tuple[np.ndarray, dict[str, float]]:
        import mitsuba as mi

        t0 = time.perf_counter()
        image = np.asarray(mi.render(self.mi_scene, seed=seed, spp=self.settings.spp))
        seconds = time.perf_counter() - t0
        s = self.settings
        # Mitsuba keeps no ray counter in its JIT variants: paths only (one per pixel sample).
        return image[..., :3].astype(np.float32), {
            "seconds": seconds, "paths": s.width * s.height * s.spp, "rays": None}


def serve(spec: WorkerSpec, requests, reply) -> None:
    if spec.side not in SIDES:
        raise ValueError(f"side {spec.side!r} is not one of {SIDES}")
    t0 = time.perf_counter()
    side = MitsubaSide(spec) if spec.side == "mitsuba" else VulkanSide(spec)
    reply({"ready": True, "one_time": side.one_time, "info": side.info,
           "startup_s": time.perf_counter() - t0, "rss_after_setup_bytes": peak_rss_bytes()})
    for line in requests:
        req = json.loads(line)
        if req["cmd"] == "exit":
            reply({"peak_rss_bytes": peak_rss_bytes()})
            return
        images, rows = [], []
        for seed in req["seeds"]:
            image, row = side.replicate(int(seed))
            images.append(image)
            rows.append(row)
        path = Path(spec.out) / f"{req['tag']}.npy"
        np.save(path, np.stack(images).astype(np.float32))
        reply({"replicates": rows, "images": str(path)})


def main(argv: list[str]) -> int:
    spec = WorkerSpec(**json.loads(Path(argv[0]).read_text()))
    protocol = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # anything else printed to stdout (native code included) goes to stderr
    sys.stdout = sys.stderr

    def reply(obj: dict[str, Any]) -> None:
        protocol.write(json.dumps(obj) + "\n")

    try:
        serve(spec, sys.stdin, reply)
    except Exception as exc:  # the parent turns this into its one-line error
        reply({"error": f"{type(exc).__name__}: {exc}"})
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
