"""The XML export opens in stock Mitsuba (a fresh interpreter that never imports the plugin) and
renders the same expectation as the plugin dict where the two coincide.

Where they coincide: stock Mitsuba has no BSDF equal to the glTF one (Lambert x (1 - F) + GGX
with the height-correlated V), so the comparison is made at max_bounces = 0, where no BRDF is
ever evaluated but everything else is: camera, film, env orientation / scale / rotation and
its filtering, textured and constant emission (with sRGB decoding), one-sided emitters,
mirrored instances, and constant BLEND / MASK alpha (null interactions). The XML is also
rendered at max_bounces = 2 with every stock approximation in play, as a smoke test.

Test: `vpt validate`'s image test (oracle.stats.image_test.compare_images: Welch tests of the
image mean, 16x16 tiles and pixels, each a statistic of independent replicates), family-wise level
1e-3, on K = 16 replicates per side; its companion feeds a dict rendered with the env rotated by
5 degrees and asserts the same check fails.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from oracle.stats.image_test import compare_images
from reference.ground_truth import render_reference
from reference.mitsuba_env import init_mitsuba
from reference.xml_export import export_xml
from scenes.model import AlphaMode, Camera, EnvMap, Material, Texture, TextureRef
from scenes.settings import RenderSettings
from tests.helpers import reference_scenes

W, H = 48, 32
K = 16
SPP = 32
ALPHA = 1e-3

STOCK_RENDER = textwrap.dedent(
    """
    import os, sys
    import numpy as np
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM-19.so")
    import mitsuba as mi
    mi.set_variant(sys.argv[3])
    scene = mi.load_file(sys.argv[1])
    k = int(sys.argv[4])
    images = [np.array(mi.render(scene, seed=1_000_000 + i), dtype=np.float64) for i in range(k)]
    np.save(sys.argv[2], np.stack(images)[..., :3])
    """
)


def stock_render(xml, out, k: int = K) -> np.ndarray:
    subprocess.run(
        [sys.executable, "-c", STOCK_RENDER, str(xml), str(out), init_mitsuba(), str(k)],
        check=True,
        timeout=300,
    )
    return np.load(out)


def exact_subset_scene(env_rotation: float = 30.0):
    rng = np.random.default_rng(7)
    env = rng.uniform(0.0, 2.0, (16, 32, 3)).astype(np.float32)
    textures = [
        Texture(name="emit", pixels=rng.integers(0, 256, (6, 5, 4), dtype=np.uint8), srgb=True)
    ]
    black = (0.0, 0.0, 0.0, 1.0)
    materials = [
        Material(
            name="tex_light",
            base_color=black,
            emissive=(2.0, 1.5, 1.0),
            emissive_texture=TextureRef(0),
        ),
        Material(name="light", base_color=black, emissive=(0.5, 1.0, 3.0)),
        Material(name="blend", base_color=(0.3, 0.3, 0.3, 0.4), alpha_mode=AlphaMode.BLEND),
        Material(name="mask_off", base_color=(1.0, 1.0, 1.0, 0.3), alpha_mode=AlphaMode.MASK),
        Material(name="opaque", base_color=(0.8, 0.8, 0.8, 1.0), metallic=0.0),
    ]
    q = reference_scenes.quad
    meshes = [
        q((-1.4, 0.6, -5), (0.6, 0, 0), (0, 0.6, 0), material=0),
        q((1.4, 0.6, -5), (0.5, 0, 0), (0, 0.5, 0), material=1),  # mirrored to the left below
        q((1.4, -0.7, -5), (-0.5, 0, 0), (0, 0.5, 0), material=1),  # back face: black
        q((0.0, 0.0, -3), (0.5, 0, 0), (0, 1.2, 0), material=2),
        q((0.0, -1.0, -4), (2.0, 0, 0), (0, 0.3, 0), material=3),
        q((-1.5, -1.2, -6), (0.4, 0, 0), (0, 0.4, 0), material=4),
    ]
    transforms = [np.eye(4)] * len(meshes)
    transforms[1] = np.diag([-1.0, 1.0, 1.0, 1.0]) @ np.eye(4)
    transforms[1][1, 3] = -1.3  # mirrored (det < 0) and moved down
    cam = Camera(
        to_world=reference_scenes.look_at((0.3, 0.2, 1.0), (0.0, 0.0, -5.0)), yfov=math.radians(55)
    )
    scene = reference_scenes.scene_of(
        meshes,
        materials,
        cam,
        EnvMap(pixels=env, scale=1.5, rotation_y_deg=env_rotation),
        transforms=transforms,
    )
    scene.textures = textures
    return scene


@pytest.fixture(scope="module")
def renders(tmp_path_factory):
    root = tmp_path_factory.mktemp("xml")
    settings = RenderSettings(W, H, spp=SPP, max_bounces=0)
    scene = exact_subset_scene()
    xml = export_xml(scene, settings, root / "export")
    stock = stock_render(xml, root / "stock.npy")
    cache = root / "cache"
    plugin = render_reference(scene, settings, replicates=K, cache_dir=cache)
    rotated = render_reference(
        exact_subset_scene(env_rotation=35.0), settings, replicates=K, cache_dir=cache
    )
    return xml, stock, plugin, rotated


def test_xml_uses_only_stock_plugins(renders):
    xml = renders[0]
    text = xml.read_text()
    assert 'type="gltf_pbr"' not in text and 'type="principled"' in text
    assert "approximation" in text.lower() or "Approximations" in text
    assert (xml.parent / "meshes" / "0000.ply").read_bytes().startswith(b"ply\n")


def test_xml_matches_dict_where_materials_coincide(renders):
    _, stock, plugin, _ = renders
    verdict = compare_images(stock, plugin.images, ALPHA)
    assert verdict.passed, verdict.summary()
    assert np.count_nonzero(plugin.mean.max(-1) > 0) > W * H // 2


def test_xml_comparison_rejects_a_rotated_env(renders):
    _, stock, _, rotated = renders
    assert not compare_images(stock, rotated.images, ALPHA).passed


def test_xml_with_every_approximation_renders(tmp_path):
    scene = exact_subset_scene()
    tex = Texture(
        name="mr",
        pixels=np.random.default_rng(1).integers(0, 256, (4, 4, 4), dtype=np.uint8),
        srgb=False,
    )
    scene.textures.append(tex)
    opaque = scene.materials[4]
    opaque.base_color_texture = TextureRef(1)
    opaque.metallic_roughness_texture = TextureRef(1)
    opaque.normal_texture = TextureRef(1)
    opaque.double_sided = True
    scene.meshes[5].tangents = np.tile([1.0, 0, 0, 1.0], (4, 1)).astype(np.float32)
    scene.materials[2].base_color_texture = TextureRef(1)  # a varying BLEND alpha
    settings = RenderSettings(16, 16, spp=4, max_bounces=2)
    images = stock_render(export_xml(scene, settings, tmp_path / "x"), tmp_path / "s.npy", k=1)
    assert np.all(np.isfinite(images)) and images.max() > 0
