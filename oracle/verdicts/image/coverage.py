"""The coverage table of the validate corpus: scenes/coverage.py's detectors, fed the
specialization constants the Vulkan pass compiles under `vpt validate`'s settings, and the rows
that count what the pass loops over or how far its rays travel (LOOP_FEATURES): a light loop
run once cannot show that it reads each light's own data, and a scene a few units wide cannot
show that a shadow ray reaches an occluder hundreds of units away."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from oracle.verdicts.image.validate import MASTER_SEED, corpus
from scenes.coverage import SCENE_DATA_FEATURES, Feature, SceneFacts, scene_facts
from scenes.manifest import Manifest
from scenes.model import Scene
from scenes.settings import RenderSettings


def validate_spec(scene: Scene, manifest: Manifest) -> dict[str, bool]:
    """The constants under validate's settings: plan_scene's RenderSettings from the budget and
    the manifest, PassOptions' default (Sobol) sampler, and no aux writes (replicates never
    write the aux images: vulkan_pt.replicates)."""
    from vulkan_pt.renderer import PassOptions
    from vulkan_pt.specialization import specialization

    b = manifest.validate
    settings = RenderSettings(width=b.width if b else 64, height=b.height if b else 64,
                              spp=b.spp if b else 32, max_bounces=manifest.max_bounces,
                              seed=MASTER_SEED, directional_lights=manifest.directional_lights)
    return specialization(scene, settings, PassOptions(aux=False))


def collect(paths: Sequence[Path] | None = None) -> list[SceneFacts]:
    """Facts of every scene of ``paths`` (default: the validate corpus)."""
    return [scene_facts(p, validate_spec) for p in (corpus() if paths is None else paths)]


LARGE_EXTENT = 1e3  # units: the scene's bounding-box diagonal above which rays travel far


def rendered_lights(f: SceneFacts) -> int:
    """Directional lights the pass's light loop runs over (none unless compiled with lights)."""
    return len(f.scene.lights) if f.spec["HAS_LIGHTS"] else 0


def scene_extent(f: SceneFacts) -> float:
    """Diagonal of the world-space bounding box of every instance's vertices."""
    corners = []
    for inst in f.scene.instances:
        p = np.asarray(f.scene.meshes[inst.mesh].positions, dtype=np.float64)
        if p.size:
            w = p @ inst.to_world[:3, :3].T + inst.to_world[:3, 3]
            corners += [w.min(axis=0), w.max(axis=0)]
    if not corners:
        return 0.0
    c = np.asarray(corners)
    return float(np.linalg.norm(c.max(axis=0) - c.min(axis=0)))


def _lights(test: Callable[[int], bool]) -> Callable[[SceneFacts], bool]:
    return lambda f: test(rendered_lights(f))


LOOP_FEATURES: list[Feature] = [
    Feature("directional lights 0", "no directional light in the light loop", _lights(
        lambda n: n == 0)),
    Feature("directional lights 1", "exactly one directional light in the light loop",
            _lights(lambda n: n == 1)),
    Feature("directional lights >= 2", "two or more directional lights in the light loop (each "
            "must use its own direction and colour)", _lights(lambda n: n >= 2)),
    Feature(f"extent > {LARGE_EXTENT:g} units", f"a bounding-box diagonal above "
            f"{LARGE_EXTENT:g} units (shadow and bounce rays travel that far)",
            lambda f: scene_extent(f) > LARGE_EXTENT),
]
# Every row of `vpt coverage`'s table: what the scene data shows, then the loop counts
COVERAGE_TABLE_FEATURES: list[Feature] = [*SCENE_DATA_FEATURES, *LOOP_FEATURES]
