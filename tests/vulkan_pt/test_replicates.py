"""render_replicates with a reused pass (the validate verdict reuses one per scene, so lavapipe
compiles a shader directory's pipeline once): the images are bit-identical to a new pass's,
whatever the pass rendered before."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from scenes import load_scene
from scenes.settings import resolve_settings
from tests.helpers.paths import SCENES
from vulkan_pt.renderer import PassOptions, Renderer
from vulkan_pt.replicates import render_replicates


def test_a_reused_pass_renders_the_same_replicates(vk_context):
    scene, manifest = load_scene(SCENES / "rosetta_card.json")
    settings = resolve_settings(manifest, width=32, height=24, spp=4, seed=7, subject="test")
    options = PassOptions(max_clamp=0.0, aux=False)
    fresh = render_replicates(scene, settings, 3, options, context=vk_context,
                              keep_images=True, first=2)
    reused = Renderer(scene, replace(settings, seed=99), options, context=vk_context)
    reused.render(5)  # other seeds, other frames first
    again = render_replicates(scene, settings, 3, options, context=vk_context,
                              keep_images=True, first=2, renderer=reused)
    assert np.array_equal(fresh.images, again.images) and fresh.seeds == again.seeds
    other = render_replicates(scene, replace(settings, seed=8), 3, options, context=vk_context,
                              keep_images=True, first=2, renderer=reused)
    assert not np.array_equal(fresh.images, other.images)  # companion: a seed does show
    with pytest.raises(ValueError, match="another scene"):
        render_replicates(load_scene(SCENES / "furnace.json")[0], settings, 2, options,
                          context=vk_context, renderer=reused)
