"""Render settings shared by both renderers (one scene model, one settings model), and the rules
derived from them."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from scenes.errors import InputError
from scenes.model import Scene


@dataclass(frozen=True)
class RenderSettings:
    """What one render needs besides the scene. ``spp`` is per replicate in render_reference."""

    width: int
    height: int
    spp: int
    max_bounces: int = 8
    seed: int = 0
    directional_lights: bool | None = None  # None: on only when env sampling is not (seed rule)
    env_sampling: bool = True

    def validate(self) -> None:
        for name in ("width", "height", "spp"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise InputError(None, f"render setting {name}={value!r} must be an int >= 1")
        if not isinstance(self.max_bounces, int) or self.max_bounces < 0:
            raise InputError(None, f"max_bounces={self.max_bounces!r} must be an int >= 0")
        # The shaders' seed is a uint32: 2^32 and above would reach the host as an overflow.
        if not isinstance(self.seed, int) or not 0 <= self.seed < 1 << 32:
            raise InputError(None, f"seed={self.seed!r} must be an int in [0, 2^32)")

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
