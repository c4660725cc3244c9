"""The specialization constants the pass compiles for a scene, computed without a device.

The pass decides them in C++ (``ReferenceViewPass::specialization``); this is the same rule in
Python so that tools (``vpt coverage``) can say which shader variants a scene reaches without
opening a Vulkan device. tests/vulkan_pt/test_specialization.py compares the two on the corpus.
"""

from __future__ import annotations

from typing import Protocol

from scenes.model import AlphaMode, Scene
from scenes.settings import RenderSettings
from vulkan_pt.gpu_scene import env_sampling_weights

# constant_id order of shaders/include/bindings.glsl
CONSTANTS = ("HAS_ENV", "ENV_NEE", "HAS_LIGHTS", "HAS_TEXTURES", "HAS_ALPHA", "USE_PCG",
             "WRITE_AUX", "HAS_NORMAL_TEXTURES", "HAS_EMISSIVE_TEXTURES")


class _Options(Protocol):  # vulkan_pt.renderer.PassOptions, without importing the renderer
    sampler: str
    aux: bool


def specialization(scene: Scene, settings: RenderSettings, options: _Options) -> dict[str, bool]:
    """``{name: value}`` as ``Renderer.pipeline_info()["features"]`` reports them."""
    has_env = scene.env is not None
    # C++ leaves env NEE off when the alias table's weights sum to zero (an all-black map).
    env_nee = has_env and settings.env_sampling and float(env_sampling_weights(scene.env).sum()) > 0
    return {
        "HAS_ENV": has_env,
        "ENV_NEE": env_nee,
        "HAS_LIGHTS": settings.directional_on(scene) and len(scene.lights) > 0,
        "HAS_TEXTURES": len(scene.textures) > 0,
        # Every uploaded mesh counts, as GpuScene::add_mesh does (the loader adds only
        # instanced ones).
        "HAS_ALPHA": any(scene.materials[m.material].alpha_mode != AlphaMode.OPAQUE
                         for m in scene.meshes),
        "USE_PCG": options.sampler == "pcg",
        "WRITE_AUX": options.aux,
        # Every uploaded material counts, as GpuScene::set_materials does.
        "HAS_NORMAL_TEXTURES": any(m.normal_texture is not None for m in scene.materials),
        "HAS_EMISSIVE_TEXTURES": any(m.emissive_texture is not None for m in scene.materials),
    }
