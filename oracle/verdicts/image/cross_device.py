"""The cross-device check: the same pass on two Vulkan devices (lavapipe and the NVIDIA driver,
``--device`` names) must have the same expected image. Driver differences in float rounding,
texture filtering and traversal order are what it rules out before a verdict made on lavapipe
speaks for the GPU.

Per scene, K replicates on device A against K on device B at the scene's validate budget, judged
by validate's statistics (the three-level Welch image test, looked at sequentially, at the
scene's Šidák share): an A/B test of two independent samples. Device B's replicates use master
seed + 1, so its replicate seeds are disjoint from A's (the Vulkan stride 7919 > K) and the two
sides are independent even on one device, where A/A must pass at the stated level.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from engines.contract import EngineConfig
from oracle.executor.provenance import local
from oracle.stats.image_test import ImageVerdict, pilot_weights
from oracle.stats.sequential import SequentialTest, SequentialVerdict
from oracle.verdicts.image.jobs import PassReference, SceneJobs, stream
from oracle.verdicts.image.validate import (
    PILOT_SEED_OFFSET,
    WEIGHT_PILOT_REPLICATES,
    ValidateOptions,
    executor_for,
    scene_budget,
    vulkan_replicates,
)

SIDE_B_SEED_OFFSET = 1  # device B's master seed is A's plus this


@dataclass
class DeviceReport:
    name: str
    devices: tuple[str, str]
    passed: bool
    alpha: float
    verdict: ImageVerdict
    sequential: SequentialVerdict
    settings: dict[str, Any]
    seconds: dict[str, float]

    def to_json(self) -> dict[str, Any]:
        v = self.verdict
        return {"name": self.name, "devices": list(self.devices), "passed": self.passed,
                "alpha": self.alpha, "p_value": v.p_value,
                "sequential_p_value": self.sequential.p_value,
                "rel_difference": v.rel_bias, "rel_difference_ci": list(v.rel_bias_ci),
                "rel_detectable_difference": v.rel_mdb_image,
                "verdict": v.to_json(), "sequential": self.sequential.to_json(),
                "settings": self.settings, "seconds": self.seconds}


def start_pair(path: Path, alpha: float, opts: ValidateOptions, contexts: dict[str, Any],
               side_a: EngineConfig, side_b: EngineConfig,
               progress: Callable[[str], None] | None = None) -> SceneJobs:
    """Plan one scene's A/B: the budget's settings, pilot weights from both devices (seeds
    offset by 2^31, a quarter of the spp), then the jobs (B in full, A look by look)."""
    say = progress or (lambda _m: None)
    start = time.perf_counter()
    scene, manifest, budget, settings = scene_budget(path, opts)
    name = manifest.name if manifest else Path(path).stem
    settings = replace(settings, spp=max(1, round(budget.spp * opts.scale)))
    k = budget.replicates
    seed_b = (opts.master_seed + SIDE_B_SEED_OFFSET) % (1 << 32)
    pilots = []
    for config, seed in ((side_a, opts.master_seed), (side_b, seed_b)):
        pilot = replace(settings, spp=max(1, settings.spp // 4),
                        seed=(seed + PILOT_SEED_OFFSET) % (1 << 32))
        side_opts = replace(opts, device=config.device, max_clamp=config.max_clamp,
                            shader_dir=config.shader_dir and Path(config.shader_dir),
                            technique=config.technique, sampler=config.sampler)
        pilots.append(vulkan_replicates(scene, pilot, WEIGHT_PILOT_REPLICATES, side_opts,
                                        contexts[config.device]))
    a, b = pilots
    # each side's variance of the test's mean, from the pilot scaled to the test's spp and K
    var = sum(r.variance_of_mean * r.replicates * r.spp / settings.spp / k for r in (a, b))
    weights = pilot_weights(0.5 * (a.mean + b.mean), var)
    say(f"{name}: {side_a.device} vs {side_b.device}, {k} x {settings.spp} spp each at "
        f"{settings.width}x{settings.height}")
    resolved = Path(path).resolve()
    reference = PassReference(resolved, replace(settings, seed=seed_b), k, side_b,
                              local(vulkan_driver=contexts[side_b.device].driver_name),
                              label=f"{name} {side_b.device}")
    test = SequentialTest(k, k, alpha, weights)
    plan = {"name": name, "pilot_seconds": time.perf_counter() - start,
            "settings": settings, "replicates": k}
    return SceneJobs(name, resolved, settings, test, reference, side_a,
                     local(vulkan_driver=contexts[side_a.device].driver_name), plan=plan, say=say)


def compare_devices(paths: list[Path], alpha: float, opts: ValidateOptions,
                    contexts: dict[str, Any], side_a: EngineConfig, side_b: EngineConfig,
                    progress: Callable[[str], None] | None = None) -> Iterator[DeviceReport]:
    """Each scene's A/B report, in order (at level ``alpha`` each)."""
    executor = executor_for(opts, contexts[side_a.device])
    ahead = 1 if executor.parallelism == 1 else 2
    starts = ((lambda p=p: start_pair(p, alpha, opts, contexts, side_a, side_b, progress))
              for p in paths)
    for run in stream(starts, executor, ahead):
        a, _, sequential = run.result()
        verdict = sequential.verdict
        passed = sequential.passed and not any(verdict.nonfinite.values())
        yield DeviceReport(
            name=run.name, devices=(side_a.device, side_b.device), passed=passed, alpha=alpha,
            verdict=verdict, sequential=sequential,
            settings={"settings": run.plan["settings"].to_json(),
                      "replicates": run.plan["replicates"], "replicates_used": a.replicates,
                      "side_a": side_a.__dict__, "side_b": side_b.__dict__,
                      "seed_b": run.reference.settings.seed},
            seconds={"a": run.vulkan_seconds(), "b": run.reference.seconds,
                     "statistics": run.statistics_seconds,
                     "pilots": run.plan["pilot_seconds"]})
