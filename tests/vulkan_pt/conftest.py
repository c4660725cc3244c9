"""Fixtures for tests that render with the Vulkan pass on lavapipe."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from scenes import load_scene
from scenes.settings import RenderSettings

SCENES = Path(__file__).resolve().parents[2] / "scenes"


@pytest.fixture(scope="session")
def vk_context():
    from vulkan_pt import _core

    return _core.Context("lavapipe", False)


def small_settings(manifest, width: int = 32, height: int = 32, **kw) -> RenderSettings:
    s = RenderSettings(
        width=width,
        height=height,
        spp=1,
        max_bounces=manifest.max_bounces,
        directional_lights=manifest.directional_lights,
    )
    return replace(s, **kw)


@pytest.fixture(scope="session")
def cornell():
    return load_scene(SCENES / "cornell.json")


@pytest.fixture(scope="session")
def default_scene():
    return load_scene(SCENES / "default.json")
