"""Engines by name: the Python entry points of the group ``vpt.engines``, so a package installed
beside the oracle adds an engine without touching it.

An engine spec is ``NAME`` or ``NAME:ARGUMENT`` (``files:DIR``: the argument is the engine's,
here a folder). Each entry point names a factory ``factory(argument, config) -> Engine``; this
project's own (vpt, mitsuba, files) are declared in its pyproject.toml like anyone else's.
One engine object per (spec, config) and process: engines keep what is expensive to make
(a Vulkan context, compiled pipelines, Mitsuba scenes) across the jobs a worker is given.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import metadata
from typing import Any

from engines.contract import Engine, EngineConfig
from vpt_common.errors import InputError

GROUP = "vpt.engines"
DEFAULT_ENGINE = "vpt"
_made: dict[tuple[str, EngineConfig], Engine] = {}


def parse_spec(spec: str) -> tuple[str, str | None]:
    """``"files:/data/run"`` -> ("files", "/data/run"); ``"vpt"`` -> ("vpt", None)."""
    name, sep, argument = spec.partition(":")
    if not name:
        raise InputError(None, f"--engine {spec!r}: no engine name before ':'")
    return name, (argument if sep else None)


def _entry_points() -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in metadata.entry_points(group=GROUP)}


def available() -> list[str]:
    """The names of every installed engine."""
    return sorted(_entry_points())


def factory(name: str) -> Callable[[str | None, EngineConfig], Engine]:
    points = _entry_points()
    if name not in points:
        raise InputError(None, f"--engine {name!r}: no such engine (installed: "
                               f"{', '.join(sorted(points)) or 'none'}; engines register under "
                               f"the entry-point group {GROUP!r})")
    return points[name].load()


def make_engine(spec: str, config: EngineConfig | None = None) -> Engine:
    """The engine a spec names, made once per process for each (spec, config)."""
    config = config or EngineConfig()
    key = (spec, config)
    if key not in _made:
        name, argument = parse_spec(spec)
        engine = factory(name)(argument, config)
        missing = [m for m in ("unsupported", "render_range", "provenance", "surface_mask",
                               "info", "shader_hooks") if not callable(getattr(engine, m, None))]
        if missing:
            raise TypeError(f"engine {name!r} lacks the contract's {', '.join(missing)} "
                            "(engines.contract.Engine)")
        _made[key] = engine
    return _made[key]


def forget(predicate: Callable[[tuple[str, EngineConfig]], bool] | None = None) -> None:
    """Drop made engines (all, or those whose key matches): tests that swap an engine's files."""
    for key in [k for k in _made if predicate is None or predicate(k)]:
        del _made[key]


def describe(spec: str) -> dict[str, Any]:
    """The spec as provenance records it."""
    name, argument = parse_spec(spec)
    return {"engine": name, "argument": argument}
