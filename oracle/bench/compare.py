"""`vpt bench --compare`'s measuring code: per corpus scene, in one run and at the same settings,
the Vulkan pass, its bare-traversal baseline and Mitsuba, each in its own worker process
(oracle.bench.worker: its own peak memory and one-time costs), measured in interleaved rounds
(Vulkan, bare, Mitsuba, then again) so that a busy neighbour on the machine weighs on all three
alike; every round's figures are kept, not only their sum.

Throughput: paths/s = paths / sampling seconds (the wall clock of the renders, one-time costs
apart), rays/s likewise (the pass's shader counters; Mitsuba has none). Equal-error time
(oracle.bench.equal_error) against a cached high-sample Mitsuba reference (reference.ground_truth).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from engines.replicates import replicate_seeds
from oracle.bench.equal_error import equal_error
from oracle.bench.traversal import stage_bare_shaders
from oracle.bench.worker import WorkerSpec, scene_settings
from scenes import CORPUS_DIR

DEFAULT_SCENES = ("default", "cornell", "furnace", "alpha")
SCENES_DIR = CORPUS_DIR
MASTER_SEED = 1 << 22  # disjoint from validate (1) and converge (2^20, 2^21)
REFERENCE_SEED = (1 << 22) + 4096


class WorkerError(RuntimeError):
    """A worker process failed; the message is its own one-line error."""


@dataclass(frozen=True)
class CompareConfig:
    scenes: tuple[Path, ...]
    size: int = 256
    spp: int = 32
    replicates: int = 3  # per side and round
    rounds: int = 2
    device: str = "lavapipe"
    mitsuba_variant: str = "llvm_ad_rgb"
    shader_dir: Path | None = None
    bare: bool = True
    baseline: bool = False  # also the pass as it was configured before (Morton order, aux on)
    target_relmse: float = 1e-3
    reference_spp: int = 256
    reference_replicates: int = 4
    use_cache: bool = True

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["scenes"] = [str(s) for s in self.scenes]
        d["shader_dir"] = None if self.shader_dir is None else str(self.shader_dir)
        return d


def scene_path(name_or_path: str) -> Path:
    """A corpus name (``cornell``) or a manifest / glTF path."""
    p = Path(name_or_path)
    if p.suffix in (".json", ".gltf", ".glb"):
        return p
    return SCENES_DIR / f"{name_or_path}.json"


class Worker:
    """A worker process; requests and replies are JSON lines (oracle.bench.worker)."""

    def __init__(self, spec: WorkerSpec, folder: Path) -> None:
        self.spec = spec
        spec_file = folder / f"{spec.side}.spec.json"
        spec_file.write_text(json.dumps(spec.to_json()))
        self.log = open(folder / f"{spec.side}.log", "w")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "oracle.bench.worker", str(spec_file)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log, text=True,
            cwd=Path(__file__).resolve().parents[2])
        self.ready = self._read()

    def _read(self) -> dict[str, Any]:
        line = self.proc.stdout.readline()
        if not line:
            self.proc.wait()
            tail = Path(self.log.name).read_text().strip().splitlines()[-1:] or ["no output"]
            raise WorkerError(f"{self.spec.side} worker exited: {tail[0]}")
        reply = json.loads(line)
        if "error" in reply:
            raise WorkerError(f"{self.spec.side} worker: {reply['error']}")
        return reply

    def send(self, **req: Any) -> None:
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()

    def receive(self) -> dict[str, Any]:
        return self._read()

    def request(self, **req: Any) -> dict[str, Any]:
        self.send(**req)
        return self._read()

    def close(self) -> dict[str, Any]:
        try:
            return self.request(cmd="exit")
        finally:
            self._done()

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self._done()

    def _done(self) -> None:
        self.proc.wait()
        self.proc.stdin.close()
        self.proc.stdout.close()
        self.log.close()


@dataclass
class SideResult:
    side: str
    rounds: list[dict[str, Any]] = field(default_factory=list)
    images: list[np.ndarray] = field(default_factory=list)
    seconds: list[float] = field(default_factory=list)
    one_time: dict[str, float] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    memory: dict[str, int] = field(default_factory=dict)

    def add_round(self, reply: dict[str, Any]) -> None:
        rows = reply["replicates"]
        secs = sum(r["seconds"] for r in rows)
        paths = sum(r["paths"] for r in rows)
        rays = None if rows[0]["rays"] is None else sum(r["rays"] for r in rows)
        self.rounds.append({
            "seconds": secs, "paths": paths, "rays": rays,
            "paths_per_second": paths / secs,
            "rays_per_second": None if rays is None else rays / secs})
        self.seconds += [r["seconds"] for r in rows]
        self.images.extend(np.load(reply["images"]))

    def totals(self) -> dict[str, Any]:
        secs = sum(r["seconds"] for r in self.rounds)
        paths = sum(r["paths"] for r in self.rounds)
        rays = None if self.rounds[0]["rays"] is None else sum(r["rays"] for r in self.rounds)
        return {"seconds": secs, "paths": paths, "rays": rays,
                "paths_per_second": paths / secs,
                "rays_per_second": None if rays is None else rays / secs,
                "rays_per_path": None if rays is None else rays / paths}


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or b == 0 else a / b


def compare_scene(path: Path, config: CompareConfig, folder: Path,
                  say: Callable[[str], None], bar=None) -> dict[str, Any]:
    from reference.ground_truth import render_reference

    base = WorkerSpec(side="vulkan", scene=str(path), size=config.size, spp=config.spp,
                      out=str(folder), device=config.device,
                      mitsuba_variant=config.mitsuba_variant,
                      shader_dir=None if config.shader_dir is None else str(config.shader_dir))
    specs = [base]
    if config.bare:
        bare_dir = stage_bare_shaders(folder / "bare_shaders", config.shader_dir)
        specs.append(replace(base, side="bare", shader_dir=str(bare_dir)))
    if config.baseline:
        specs.append(replace(base, side="baseline", aux=True, primitive_order="morton"))
    specs.append(replace(base, side="mitsuba"))
    scene, settings = scene_settings(base)
    name = Path(path).stem
    say(f"{name}: reference {config.reference_replicates} x {config.reference_spp} spp "
        "(Mitsuba, cached)")
    ref = render_reference(scene, replace(settings, spp=config.reference_spp, seed=REFERENCE_SEED),
                           config.reference_replicates, use_cache=config.use_cache)

    results = {s.side: SideResult(s.side) for s in specs}
    workers: dict[str, Worker] = {}
    try:
        for s in specs:  # one at a time: each one's set-up costs are measured on a quiet machine
            say(f"{name}: starting the {s.side} worker")
            workers[s.side] = Worker(s, folder)
            results[s.side].one_time = workers[s.side].ready["one_time"]
            results[s.side].info = workers[s.side].ready["info"]
            results[s.side].memory["rss_after_setup_bytes"] = \
                workers[s.side].ready["rss_after_setup_bytes"]
        for r in range(config.rounds):
            for s in specs:
                renderer = "mitsuba" if s.side == "mitsuba" else "vulkan"
                seeds = replicate_seeds(MASTER_SEED + r, config.replicates, renderer)
                say(f"{name}: round {r + 1}/{config.rounds}, {s.side}")
                results[s.side].add_round(
                    workers[s.side].request(cmd="measure", seeds=seeds, tag=f"{s.side}_{r}"))
                if bar is not None:
                    bar.update(1)
        for side, w in list(workers.items()):
            results[side].memory["peak_rss_bytes"] = w.close()["peak_rss_bytes"]
            del workers[side]
    finally:
        for w in workers.values():
            w.kill()

    sides = {}
    for side, res in results.items():
        sides[side] = {"rounds": res.rounds, **res.totals(), "one_time": res.one_time,
                       "info": res.info, "memory": res.memory}
        if side in ("vulkan", "mitsuba"):  # the bare pass renders black: no error to speak of
            sides[side]["equal_error"] = equal_error(
                np.stack(res.images), res.seconds, ref.mean, ref.variance_of_mean, config.spp,
                config.target_relmse).to_json()
    vk, mi = sides["vulkan"], sides["mitsuba"]
    ratios: dict[str, Any] = {
        "paths_per_second_vulkan_over_mitsuba": _ratio(vk["paths_per_second"],
                                                       mi["paths_per_second"]),
        "per_round_paths_per_second_vulkan_over_mitsuba": [
            _ratio(a["paths_per_second"], b["paths_per_second"])
            for a, b in zip(vk["rounds"], mi["rounds"], strict=True)],
        "time_to_target_mitsuba_over_vulkan": _ratio(
            mi["equal_error"]["time_to_target_s"], vk["equal_error"]["time_to_target_s"]),
    }
    if "baseline" in sides:
        ratios["paths_per_second_vulkan_over_baseline"] = _ratio(
            vk["paths_per_second"], sides["baseline"]["paths_per_second"])
        ratios["per_round_paths_per_second_vulkan_over_baseline"] = [
            _ratio(a["paths_per_second"], b["paths_per_second"])
            for a, b in zip(vk["rounds"], sides["baseline"]["rounds"], strict=True)]
    if "bare" in sides:
        bare = sides["bare"]
        ratios["rays_per_second_pt_over_bare"] = _ratio(vk["rays_per_second"],
                                                        bare["rays_per_second"])
        ratios["per_round_rays_per_second_pt_over_bare"] = [
            _ratio(a["rays_per_second"], b["rays_per_second"])
            for a, b in zip(vk["rounds"], bare["rounds"], strict=True)]
    return {"name": name, "scene": str(path), "settings": settings.to_json(),
            "reference": {"spp": config.reference_spp, "replicates": ref.replicates,
                          "cache_hit": bool(ref.info.get("cache_hit"))},
            "sides": sides, "ratios": ratios}


def compare(config: CompareConfig, say: Callable[[str], None], bar=None,
            work_dir: Path | None = None) -> list[dict[str, Any]]:
    with tempfile.TemporaryDirectory(prefix="vpt-bench-", dir=work_dir) as tmp:
        out = []
        for path in config.scenes:
            folder = Path(tmp) / Path(path).stem
            folder.mkdir()
            out.append(compare_scene(path, config, folder, say, bar))
        return out
