"""The built-in pass as an engine behind the seam (``--engine vpt``, the default): replicates of the
reference-view pass on lavapipe or a GPU, bit for bit those of one pass rendering them in turn.

One object per (configuration, process) keeps what is expensive to make: a Vulkan context per
device and the last few passes (a scene, its settings and its shader directory), since a verdict
renders one or two scenes at a time. Replicate k renders with the seed the oracle hands it and from
the frame seed the one-process loop would have reached (``k * spp``), so a range rendered on any
worker is what the sequential loop renders on the same device type.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from engines.contract import EngineConfig, ReplicateRange, ShaderHooks, request_seeds
from scenes.model import Scene
from scenes.settings import RenderSettings
from vulkan_pt.renderer import PassOptions, Renderer, RenderStats, open_context
from vulkan_pt.shader_compiler import check_shader_dir

RENDERERS_KEPT = 2
SEED_STREAM = "vulkan"
# One Vulkan context per device and process, shared by every engine object (and by a caller that
# already opened one: use_context).
_contexts: dict[str, Any] = {}


def use_context(device: str, context: Any) -> None:
    """Render on an already open context for ``device`` in this process."""
    _contexts[device] = context


def context_for(device: str) -> Any:
    if device not in _contexts:
        _contexts[device] = open_context(device)
    return _contexts[device]


def files_digest(*paths: str | Path | None) -> str:
    """What the files say, not their names: a temporary shader directory's name may come back
    with other shaders in it (mutants), a scene file may be rewritten (stress cases)."""
    h = hashlib.sha256()
    for path in paths:
        if path is None:
            continue
        p = Path(path)
        for f in sorted(p.rglob("*")) if p.is_dir() else [p]:
            if f.is_file():
                h.update(f"{f.relative_to(p) if p.is_dir() else f.name}".encode())
                h.update(hashlib.sha256(f.read_bytes()).digest())
    return h.hexdigest()


def pass_options(config: EngineConfig, aux: bool = False) -> PassOptions:
    return PassOptions(max_clamp=config.max_clamp,
                       shader_dir=Path(config.shader_dir) if config.shader_dir else None,
                       device=config.device, technique=config.technique, sampler=config.sampler,
                       aux=aux)


@dataclass
class VptEngine:
    """The reference-view pass of vulkan_pt/ (the seed's design, this project's shaders)."""

    config: EngineConfig = field(default_factory=EngineConfig)
    name: str = "vpt"
    seed_stream: str = SEED_STREAM
    _renderers: OrderedDict[Any, tuple[Renderer, int]] = field(default_factory=OrderedDict)

    def unsupported(self, scene_path: Path, scene: Scene) -> str | None:
        return None  # the pass renders every scene the shared loader accepts

    def provenance(self) -> str:
        return context_for(self.config.device).driver_name

    def _renderer(self, scene_path: Path, settings: RenderSettings) -> tuple[Renderer, int]:
        from scenes import load_scene

        key = (str(scene_path), tuple(sorted(replace(settings, seed=0).to_json().items())),
               files_digest(scene_path, self.config.shader_dir))
        if key in self._renderers:
            self._renderers.move_to_end(key)
        else:
            # A job names its scene by path: the worker loads it (the coordinator's copy is not
            # shipped), so the scene a pass renders is the file's as it is now.
            scene, _ = load_scene(Path(scene_path))
            renderer = Renderer(scene, settings, pass_options(self.config),
                                context=context_for(self.config.device))
            self._renderers[key] = (renderer, renderer.frame_seed)
            while len(self._renderers) > RENDERERS_KEPT:
                self._renderers.popitem(last=False)
        return self._renderers[key]

    def render_range(self, scene_path: Path, settings: RenderSettings, first: int,
                     stop: int) -> ReplicateRange:
        renderer, first_frame = self._renderer(scene_path, settings)
        seeds = request_seeds(settings, first, stop, self.seed_stream)
        images, seconds, total = [], [], RenderStats()
        for k, seed in zip(range(first, stop), seeds, strict=True):
            renderer.apply_settings(replace(settings, seed=seed))
            renderer.reset()
            # where the one-process loop (one pass, K replicates in turn) starts replicate k
            renderer.frame_seed = (first_frame + k * settings.spp) % (1 << 32)
            stats = renderer.render(settings.spp)
            images.append(renderer.accumulation())
            seconds.append(stats.seconds)
            total.add(asdict(stats))
        return ReplicateRange(seeds, np.stack(images), seconds, asdict(total))

    def surface_mask(self, scene_path: Path, scene: Scene,
                     settings: RenderSettings) -> np.ndarray:
        """First hits on a surface in ``settings.spp`` samples after one warm-up frame (the aux
        normal is zero where every sample escaped)."""
        # the pass's default technique and sampler: the mask is the same whatever is judged
        options = replace(pass_options(self.config, aux=True), technique="mis", sampler="sobol")
        pilot = Renderer(scene, settings, options, context=context_for(self.config.device))
        pilot.render(1)
        pilot.render(settings.spp)
        return np.linalg.norm(pilot.normal(), axis=-1) > 0

    def info(self, counters: dict[str, float]) -> dict[str, Any]:
        names = RenderStats.__dataclass_fields__
        return {"stats": RenderStats(**{k: v for k, v in counters.items() if k in names}
                                     ).to_json()}

    def shader_hooks(self) -> ShaderHooks:
        return ShaderHooks(check_dir=lambda p: check_shader_dir(p, "--shader-dir"),
                           battery=True, stress_cases=True)


def make(argument: str | None, config: EngineConfig) -> VptEngine:
    """The entry point ``vpt`` (no argument)."""
    if argument:
        raise ValueError(f"engine 'vpt' takes no argument (got {argument!r}); "
                         "judge a copy of its shaders with --shader-dir")
    return VptEngine(config)
