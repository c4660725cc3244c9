"""Render settings shared by both renderers (one scene model, one settings model), the rules
derived from them, and the one place where a scene's settings are decided: the defaults, the
bounds (which ``RenderSettings.validate`` enforces for the Python API and the CLI alike) and
``resolve_settings``, which turns a manifest (or none, for a bare glTF) and overrides into
settings.

Sizes are bounded by memory, not by patience: spp only costs time, so its bound is generous;
image size decides how much both renderers hold at once, so its bound is tight.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Protocol

from scenes.errors import InputError
from scenes.model import Scene

# The one set of defaults. A bare glTF renders as a manifest that names only its glTF would, in
# every command (`vpt render`, `reference`, `export`, `validate`, `converge`, `bench`).
DEFAULT_WIDTH = 64
DEFAULT_HEIGHT = 64
DEFAULT_SPP = 256
DEFAULT_MAX_BOUNCES = 8  # surface vertices that gather light

MAX_SIDE = 16384  # one image side (a Vulkan image dimension every device supports)
# Pixels of one image: 4096 x 4096. The Vulkan pass keeps ~5 float32 RGBA images of that size
# (accumulation, albedo, normal, denoised, staging), 1.3 GiB; 16384 x 16384 would be 20 GiB.
MAX_PIXELS = 1 << 24
MAX_SPP = 1 << 24  # samples per pixel (and per replicate); the sample index is 32-bit
MAX_BOUNCES = 64  # the pass refuses more (reference_view_pass.cpp)
MAX_SEED = 2**32 - 1  # the shaders' seed is a uint32

# How the CLI names each setting in its messages (the Python API names the field).
CLI_OPTIONS = {"width": "--width", "height": "--height", "spp": "--spp",
               "max_bounces": "--max-bounces", "seed": "--seed"}


def check_int(
    option: str, value: int, low: int, high: int, subject: Path | str | None = None
) -> None:
    """``low <= value <= high`` or an InputError naming ``option`` (and ``subject``, a file)."""
    if not low <= value <= high:
        raise InputError(subject, f"{option} {value} is outside {low}..{high}")


def check_image_size(
    width: int,
    height: int,
    subject: Path | str | None = None,
    options: tuple[str, str] = ("--width", "--height"),
) -> None:
    """Each side in 1..MAX_SIDE and at most MAX_PIXELS in all; ``options`` name the two sides."""
    check_int(options[0], width, 1, MAX_SIDE, subject)
    check_int(options[1], height, 1, MAX_SIDE, subject)
    if width * height > MAX_PIXELS:
        raise InputError(
            subject,
            f"{'/'.join(dict.fromkeys(options))} {width}x{height} is {width * height} pixels, more "
            f"than the limit of {MAX_PIXELS} (4096x4096): refused, both renderers would hold "
            "several images of that size",
        )


@dataclass(frozen=True)
class RenderSettings:
    """What one render needs besides the scene. ``spp`` is per replicate in render_reference."""

    width: int
    height: int
    spp: int
    max_bounces: int = DEFAULT_MAX_BOUNCES
    seed: int = 0
    directional_lights: bool | None = None  # None: on only when env sampling is not (seed rule)
    env_sampling: bool = True

    def validate(self, subject: Path | str | None = None,
                 names: Mapping[str, str] | None = None) -> None:
        """Every bound, lower and upper; ``names`` maps a field to what the caller's user calls
        it (the CLI's options), ``subject`` is the file the settings came from."""
        name = {f: f for f in CLI_OPTIONS} | dict(names or {})
        for f in CLI_OPTIONS:
            value = getattr(self, f)
            if not isinstance(value, int) or isinstance(value, bool):
                raise InputError(subject, f"{name[f]} {value!r} must be an int")
        check_image_size(self.width, self.height, subject, (name["width"], name["height"]))
        check_int(name["spp"], self.spp, 1, MAX_SPP, subject)
        check_int(name["max_bounces"], self.max_bounces, 0, MAX_BOUNCES, subject)
        check_int(name["seed"], self.seed, 0, MAX_SEED, subject)

    @property
    def max_depth(self) -> int:
        """Mitsuba's max_depth: B bounces gather light at B vertices, so B + 1 path segments."""
        return self.max_bounces + 1

    @property
    def rr_depth(self) -> int:
        """Mitsuba starts roulette when depth > rr_depth: one past max_depth never triggers it."""
        return self.max_depth + 1

    def directional_on(self, scene: Scene) -> bool:
        """The seed's rule: directional lights are on by default only without env sampling."""
        if self.directional_lights is not None:
            return self.directional_lights
        return not (scene.env is not None and self.env_sampling)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


class SettingsSource(Protocol):
    """What a manifest holds of the settings (scenes.manifest.Manifest)."""

    width: int
    height: int
    spp: int
    max_bounces: int
    directional_lights: bool | None


def resolve_settings(
    manifest: SettingsSource | None,
    *,
    width: int | None = None,
    height: int | None = None,
    spp: int | None = None,
    max_bounces: int | None = None,
    seed: int = 0,
    subject: Path | str | None = None,
    names: Mapping[str, str] | None = None,
) -> RenderSettings:
    """A scene's settings: each override that is not None wins, else the manifest's value, else
    the default (a bare glTF, ``manifest`` None, gets the defaults a manifest gets). Validated:
    a bound broken is an InputError naming ``subject`` and the setting (``names``)."""

    def pick(override: int | None, key: str, default: int) -> int:
        if override is not None:
            return override
        return getattr(manifest, key) if manifest is not None else default

    settings = RenderSettings(
        width=pick(width, "width", DEFAULT_WIDTH),
        height=pick(height, "height", DEFAULT_HEIGHT),
        spp=pick(spp, "spp", DEFAULT_SPP),
        max_bounces=pick(max_bounces, "max_bounces", DEFAULT_MAX_BOUNCES),
        seed=seed,
        directional_lights=manifest.directional_lights if manifest is not None else None,
    )
    settings.validate(subject, names)
    return settings
