"""Settings for tests that render with the Vulkan pass: small images, one sample by default."""

from __future__ import annotations

from dataclasses import replace

from scenes.settings import RenderSettings


def small_settings(manifest, width: int = 32, height: int = 32, **kw) -> RenderSettings:
    s = RenderSettings(
        width=width,
        height=height,
        spp=1,
        max_bounces=manifest.max_bounces,
        directional_lights=manifest.directional_lights,
    )
    return replace(s, **kw)
