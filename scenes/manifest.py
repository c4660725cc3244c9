"""Scene manifests: the JSON files in ``scenes/`` naming a glTF, an env map and render settings."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from scenes.errors import InputError
from scenes.settings import (
    DEFAULT_HEIGHT,
    DEFAULT_MAX_BOUNCES,
    DEFAULT_SPP,
    DEFAULT_WIDTH,
    MAX_SIDE,
)

# key -> (accepted JSON types, default); "name" and "gltf" have no default: they are required.
_SCHEMA: dict[str, tuple[tuple[type, ...], Any]] = {
    "name": ((str,), None),
    "gltf": ((str,), None),
    "env": ((str, type(None)), None),
    "env_scale": ((int, float), 1.0),
    "env_rotation_deg": ((int, float), 0.0),
    "width": ((int,), DEFAULT_WIDTH),
    "height": ((int,), DEFAULT_HEIGHT),
    "spp": ((int,), DEFAULT_SPP),
    "max_bounces": ((int,), DEFAULT_MAX_BOUNCES),
    "directional_lights": ((bool, type(None)), None),
    "tests": ((list,), []),
    "description": ((str,), ""),
    "validate": ((dict, type(None)), None),
    "camera": ((dict, str, int, type(None)), None),
}
# `vpt validate`'s budget for a scene: image size, and per side the spp of one replicate and the
# number of independent replicates (K >= 2: the variance comes from them).
_BUDGET_KEYS = ("width", "height", "spp", "replicates", "reference_spp", "reference_replicates")
_REQUIRED = ("name", "gltf")


@dataclass
class Manifest:
    """A validated manifest; ``gltf`` and ``env`` are resolved against the manifest's folder."""

    path: Path  # the manifest file itself
    name: str
    gltf: Path
    env: Path | None = None
    env_scale: float = 1.0
    env_rotation_deg: float = 0.0
    width: int = DEFAULT_WIDTH
    height: int = DEFAULT_HEIGHT
    spp: int = DEFAULT_SPP
    max_bounces: int = DEFAULT_MAX_BOUNCES
    directional_lights: bool | None = None  # None: the default rule (on only without env NEE)
    tests: list[str] = field(default_factory=list)
    description: str = ""
    validate: ValidateBudget | None = None
    # None: the glTF's first camera (else auto); "auto", a glTF camera index or name as
    # `--camera` takes them; or an explicit look-at camera.
    camera: str | LookAt | None = None


@dataclass(frozen=True)
class LookAt:
    """A manifest's own camera: ``eye`` looks at ``target``; ``yfov`` in radians, as glTF's."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    yfov: float = math.radians(45.0)
    znear: float = 0.01


@dataclass(frozen=True)
class ValidateBudget:
    width: int
    height: int
    spp: int  # per Vulkan replicate
    replicates: int
    reference_spp: int  # per Mitsuba replicate
    reference_replicates: int


def load_manifest(path: Path) -> Manifest:
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "manifest not found")
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise InputError(path, f"malformed JSON: not UTF-8 ({exc})") from exc
    except json.JSONDecodeError as exc:
        raise InputError(
            path, f"malformed JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from exc
    except RecursionError as exc:
        raise InputError(path, "malformed JSON: nested too deeply") from exc
    if not isinstance(raw, dict):
        raise InputError(path, "a manifest must be a JSON object")

    unknown = sorted(set(raw) - set(_SCHEMA))
    if unknown:
        raise InputError(
            path, f"unknown key(s) {', '.join(unknown)}; allowed: {', '.join(_SCHEMA)}"
        )
    missing = [k for k in _REQUIRED if k not in raw]
    if missing:
        raise InputError(path, f"missing required key(s): {', '.join(missing)}")

    values: dict[str, Any] = {}
    for key, (types, default) in _SCHEMA.items():
        value = raw.get(key, default)
        # bool is an int subclass in Python; JSON true must not pass as a number.
        if not isinstance(value, types) or (isinstance(value, bool) and bool not in types):
            names = " or ".join("null" if t is type(None) else t.__name__ for t in types)
            raise InputError(path, f"{key!r} must be {names}, got {value!r}")
        values[key] = value

    for key in ("width", "height"):
        if not 1 <= values[key] <= MAX_SIDE:
            raise InputError(path, f"{key!r} {values[key]} must be in [1, {MAX_SIDE}]")
    if values["spp"] < 1:
        raise InputError(path, f"'spp' {values['spp']} must be >= 1")
    if values["max_bounces"] < 0:
        raise InputError(path, f"'max_bounces' {values['max_bounces']} must be >= 0")
    if not (math.isfinite(values["env_scale"]) and values["env_scale"] >= 0.0):
        raise InputError(path, f"'env_scale' {values['env_scale']} must be finite and >= 0")
    if not math.isfinite(values["env_rotation_deg"]):
        raise InputError(path, "'env_rotation_deg' must be finite")
    if not all(isinstance(t, str) for t in values["tests"]):
        raise InputError(path, "'tests' must be a list of strings")

    budget = _budget(path, values["validate"]) if values["validate"] is not None else None
    gltf = _resolve(path, values["gltf"], "gltf")
    env = _resolve(path, values["env"], "env") if values["env"] is not None else None
    return Manifest(
        path=path,
        name=values["name"],
        gltf=gltf,
        env=env,
        env_scale=float(values["env_scale"]),
        env_rotation_deg=float(values["env_rotation_deg"]),
        width=values["width"],
        height=values["height"],
        spp=values["spp"],
        max_bounces=values["max_bounces"],
        directional_lights=values["directional_lights"],
        tests=list(values["tests"]),
        description=values["description"],
        validate=budget,
        camera=_camera(path, values["camera"]),
    )


def _camera(path: Path, raw: Any) -> str | LookAt | None:
    if raw is None or isinstance(raw, str):
        return raw
    if isinstance(raw, int):
        if isinstance(raw, bool) or raw < 0:
            raise InputError(path, f"'camera' {raw!r} must be a camera index >= 0")
        return str(raw)
    allowed = ("eye", "target", "up", "yfov", "znear")
    unknown = sorted(set(raw) - set(allowed))
    missing = [k for k in ("eye", "target") if k not in raw]
    if unknown or missing:
        raise InputError(path, f"'camera' takes the keys {', '.join(allowed)} (eye and target "
                               f"required; unknown: {unknown or 'none'}, missing: "
                               f"{missing or 'none'})")
    values: dict[str, Any] = {}
    for key in ("eye", "target", "up"):
        if key in raw:
            v = raw[key]
            ok = isinstance(v, list) and len(v) == 3 and all(
                isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
                for x in v)
            if not ok:
                raise InputError(path, f"'camera.{key}' {v!r} must be 3 finite numbers")
            values[key] = tuple(float(x) for x in v)
    for key, low, high in (("yfov", 0.0, math.pi), ("znear", 0.0, math.inf)):
        if key in raw:
            v = raw[key]
            if (not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v)
                    or not low < v < high):
                raise InputError(path, f"'camera.{key}' {v!r} must be a number in ({low}, {high})")
            values[key] = float(v)
    return LookAt(**values)


def _budget(path: Path, raw: dict[str, Any]) -> ValidateBudget:
    unknown = sorted(set(raw) - set(_BUDGET_KEYS))
    missing = [k for k in _BUDGET_KEYS if k not in raw]
    if unknown or missing:
        raise InputError(path, f"'validate' needs exactly the keys {', '.join(_BUDGET_KEYS)}"
                         f" (unknown: {unknown or 'none'}, missing: {missing or 'none'})")
    for key in _BUDGET_KEYS:
        value = raw[key]
        low = 2 if key.endswith("replicates") else 1
        high = MAX_SIDE if key in ("width", "height") else 1 << 20
        if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
            raise InputError(path, f"'validate.{key}' {value!r} must be an int in [{low}, {high}]")
    return ValidateBudget(**{k: raw[k] for k in _BUDGET_KEYS})


def _resolve(manifest: Path, relative: str, key: str) -> Path:
    target = (manifest.parent / relative).resolve()
    if not target.is_file():
        raise InputError(target, f"file not found ({key!r} of manifest {manifest})")
    return target
