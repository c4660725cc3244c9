"""vulkan_pt.specialization (Python, no device) says what ReferenceViewPass::specialization
(C++) compiles: on every corpus scene under its manifest's settings, and with the PCG sampler."""

from __future__ import annotations

import pytest

from scenes import load_scene
from tests.helpers.paths import SCENES
from tests.helpers.vulkan import small_settings
from vulkan_pt.renderer import PassOptions, Renderer
from vulkan_pt.specialization import specialization


@pytest.mark.parametrize("path", sorted(SCENES.glob("*.json")), ids=lambda p: p.stem)
def test_python_rule_matches_the_pass(vk_context, path):
    scene, manifest = load_scene(path)
    for options in (PassOptions(), PassOptions(sampler="pcg"), PassOptions(aux=False)):
        settings = small_settings(manifest, 8, 8)
        r = Renderer(scene, settings, options, context=vk_context)
        assert specialization(scene, settings, options) == r.pipeline_info()["features"]
