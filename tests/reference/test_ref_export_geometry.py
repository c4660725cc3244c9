"""World-space meshes: winding and frames under instance transforms, emitter sidedness, alpha,
env orientation, and the dict's shape (only what the scene uses)."""

from __future__ import annotations

import math

import numpy as np

from reference.exporter import export_dict
from reference.geometry import world_mesh
from reference.ground_truth import render_reference
from scenes.model import AlphaMode, Camera, DirectionalLight, EnvMap, Material
from scenes.settings import RenderSettings
from tests.helpers import reference_scenes


def light(**kw) -> Material:
    return Material(
        name="light", base_color=(0, 0, 0, 1), metallic=0.0, emissive=(2.0, 2.0, 2.0), **kw
    )


def mirror_x() -> np.ndarray:
    return np.diag([-1.0, 1.0, 1.0, 1.0])


def test_negative_determinant_keeps_front_faces_and_frames():
    quad = reference_scenes.quad(center=(1, 0, 0), right=(1, 0, 0), up=(0, 1, 0))
    quad.tangents = np.tile([1.0, 0.0, 0.0, 1.0], (4, 1)).astype(np.float32)
    scene = reference_scenes.scene_of([quad], [light()], None, transforms=[mirror_x()])
    wm = world_mesh(scene, 0)
    np.testing.assert_allclose(wm.face_normals(), [[0, 0, 1]] * 2, atol=1e-6)  # still +z
    np.testing.assert_allclose(wm.normals, [[0, 0, 1]] * 4, atol=1e-6)
    np.testing.assert_allclose(wm.positions[:, 0], -quad.positions[:, 0])
    # bitangent B = w cross(N, T) must be the image of the object's (+y): w flips with det
    t, w = wm.tangents[0, :3], wm.tangents[0, 3]
    np.testing.assert_allclose(w * np.cross(wm.normals[0], t), [0, 1, 0], atol=1e-6)


def test_non_uniform_scale_uses_the_inverse_transpose():
    quad = reference_scenes.quad(center=(0, 0, 0), right=(1, 0, 0), up=(0, 1, 0))
    quad.normals = np.tile(np.array([1.0, 0.0, 1.0]) / math.sqrt(2), (4, 1)).astype(np.float32)
    scene = reference_scenes.scene_of([quad], [light()], None, transforms=[np.diag([2.0, 1, 1, 1])])
    n = world_mesh(scene, 0).normals[0]
    np.testing.assert_allclose(n, np.array([0.5, 0, 1]) / np.linalg.norm([0.5, 0, 1]), atol=1e-6)


def _two_quads_scene(transforms, double_sided=False):
    cam = Camera(to_world=np.eye(4), yfov=math.radians(50))
    left = reference_scenes.quad(center=(-1.2, 0, -4), right=(0.8, 0, 0), up=(0, 0.8, 0))
    # faces -z
    right = reference_scenes.quad(center=(1.2, 0, -4), right=(-0.8, 0, 0), up=(0, 0.8, 0))
    return reference_scenes.scene_of(
        [left, right], [light(double_sided=double_sided)], cam, transforms=transforms
    )


def test_emission_sidedness_follows_double_sided():
    scene = _two_quads_scene(None)
    res = render_reference(scene, RenderSettings(32, 16, spp=16, max_bounces=0), replicates=2)
    assert np.all(res.mean[6:10, 8:14] == 2.0)  # front face towards the camera
    assert np.all(res.mean[6:10, 18:24] == 0.0)  # single-sided back face: black
    # double-sided materials emit from both faces (glTF doubleSided; docs/conventions.md, Lights)
    scene = _two_quads_scene(None, double_sided=True)
    res = render_reference(scene, RenderSettings(32, 16, spp=16, max_bounces=0), replicates=2)
    assert np.all(res.mean[6:10, 18:24] == 2.0)


def test_mirrored_instance_still_emits_towards_its_front():
    """Mirror the left quad to the right: it keeps facing the camera (glTF's winding rule)."""
    scene = _two_quads_scene([mirror_x(), np.eye(4)])
    scene.instances = scene.instances[:1]  # the mirrored left quad alone
    res = render_reference(scene, RenderSettings(32, 16, spp=16, max_bounces=0), replicates=2)
    assert np.all(res.mean[6:10, 18:24] == 2.0)
    assert np.all(res.mean[6:10, 8:14] == 0.0)


def test_env_orientation_and_scale():
    """u = 0.25 faces +X (docs/conventions.md): a one-column-lit map seen straight along +X."""
    px = np.zeros((8, 16, 3), dtype=np.float32)
    px[:, 4] = 1.0  # column 4 covers u in [0.25, 0.3125)
    px[:, 3] = 1.0
    cam = Camera(to_world=reference_scenes.look_at((0, 0, 0), (1, 0, 0)), yfov=math.radians(2))
    scene = reference_scenes.scene_of([], [], cam, EnvMap(pixels=px, scale=3.0))
    res = render_reference(scene, RenderSettings(4, 4, spp=16, max_bounces=0), replicates=2)
    np.testing.assert_allclose(res.mean, 3.0, rtol=1e-5)
    scene.env.rotation_y_deg = 90.0  # now -Z is lit... and +X is not
    res = render_reference(scene, RenderSettings(4, 4, spp=16, max_bounces=0), replicates=2)
    np.testing.assert_allclose(res.mean, 0.0, atol=1e-6)


def test_blend_alpha_lets_light_through_in_expectation():
    cam = Camera(to_world=np.eye(4), yfov=math.radians(30))
    card = reference_scenes.quad(center=(0, 0, -3), right=(2, 0, 0), up=(0, 2, 0))
    glass = Material(
        name="card",
        base_color=(0.0, 0.0, 0.0, 0.3),
        metallic=0.0,
        roughness=1.0,
        alpha_mode=AlphaMode.BLEND,
    )
    scene = reference_scenes.scene_of([card], [glass], cam, reference_scenes.uniform_env(1.0))
    assert export_dict(scene, RenderSettings(4, 4, 1))["integrator"]["type"] == "volpath"
    res = render_reference(scene, RenderSettings(8, 8, spp=256, max_bounces=0), replicates=4)
    # seen through with probability 1 - alpha, the black card adds nothing at B = 0
    sd = np.sqrt(res.variance_of_mean)
    assert np.all(np.abs(res.mean - 0.7) < 6 * sd + 1e-3)
    assert not np.all(np.abs(res.mean - 0.68) < 6 * sd + 1e-3)  # companion: a wrong alpha


def test_directional_lights_follow_the_seed_rule():
    cam = Camera(to_world=np.eye(4), yfov=math.radians(30))
    scene = reference_scenes.scene_of([], [], cam, reference_scenes.uniform_env(1.0))
    scene.lights = [DirectionalLight(direction=np.array([0, -1.0, 0]), irradiance=(3, 3, 3))]

    def names(s: RenderSettings) -> set[str]:
        return {k for k in export_dict(scene, s) if k.startswith("light_")}

    assert names(RenderSettings(4, 4, 1)) == set()  # env sampling on -> off by default
    assert names(RenderSettings(4, 4, 1, directional_lights=True)) == {"light_0"}
    assert names(RenderSettings(4, 4, 1, env_sampling=False)) == {"light_0"}
    scene.env = None
    assert names(RenderSettings(4, 4, 1)) == {"light_0"}
    assert names(RenderSettings(4, 4, 1, directional_lights=False)) == set()


def test_only_used_materials_and_nonzero_env_are_exported():
    cam = Camera(to_world=np.eye(4), yfov=math.radians(30))
    quad = reference_scenes.quad(center=(0, 0, -3), right=(1, 0, 0), up=(0, 1, 0))
    scene = reference_scenes.scene_of(
        [quad], [Material(name="used"), Material(name="unused")], cam,
        reference_scenes.uniform_env(0.0),
    )
    d = export_dict(scene, RenderSettings(4, 4, 1))
    assert "env" not in d
    assert [k for k in d if k.startswith("shape_")] == ["shape_0"]
    assert d["integrator"]["type"] == "path"


def test_texture_top_row_is_the_quads_top_edge():
    """uv (0, 0) is the image's top-left (glTF); the quad helper puts it at its top-left corner."""
    from scenes.model import Texture, TextureRef

    colours = np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]], np.uint8)
    px = np.kron(colours, np.ones((4, 4, 1), dtype=np.uint8))  # 8x8, 4x4 blocks
    px = np.concatenate([px, np.full((8, 8, 1), 255, np.uint8)], axis=-1)
    cam = Camera(to_world=np.eye(4), yfov=math.radians(30))
    quad = reference_scenes.quad(center=(0, 0, -4), right=(1, 0, 0), up=(0, 1, 0))
    mat = Material(
        name="t", base_color=(0, 0, 0, 1), emissive=(1, 1, 1), emissive_texture=TextureRef(0)
    )
    scene = reference_scenes.scene_of([quad], [mat], cam)
    scene.textures = [Texture(name="quadrants", pixels=px, srgb=True, wrap_s=33071, wrap_t=33071)]
    res = render_reference(scene, RenderSettings(32, 32, spp=16, max_bounces=0), replicates=2)
    # the quad spans pixels ~[9, 23); sample the middle of each quadrant
    top_left, top_right = res.mean[12, 12], res.mean[12, 20]
    bottom_left, bottom_right = res.mean[20, 12], res.mean[20, 20]
    np.testing.assert_allclose(top_left, [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(top_right, [0, 1, 0], atol=1e-6)
    np.testing.assert_allclose(bottom_left, [0, 0, 1], atol=1e-6)
    np.testing.assert_allclose(bottom_right, [1, 1, 1], atol=1e-6)


def test_directional_light_irradiance_and_direction():
    """A grey plane lit head-on along -Z by E = 2 seen almost straight on from far away: each
    pixel is E f(v, l) (n.l) with l = +Z, by the contract's formula (B = 1, no env)."""
    from tests.helpers.albedo_quadrature import brdf

    cam = Camera(
        to_world=reference_scenes.look_at((0, 0.05 * 40, 40), (0, 0, 0)), yfov=math.radians(1.0)
    )
    quad = reference_scenes.quad(center=(0, 0, 0), right=(5, 0, 0), up=(0, 5, 0))
    mat = Material(name="grey", base_color=(0.6, 0.6, 0.6, 1), metallic=0.0, roughness=0.7)
    scene = reference_scenes.scene_of([quad], [mat], cam)
    scene.lights = [DirectionalLight(direction=np.array([0.0, 0.0, -1.0]), irradiance=(2, 2, 2))]
    res = render_reference(scene, RenderSettings(4, 4, spp=4, max_bounces=1), replicates=2)
    v = np.array([0.0, 0.05, 1.0])
    nv = v[2] / np.linalg.norm(v)
    towards_light = np.array([[0.0, 0.0, 1.0]])  # = n, so n.l = 1
    expected = 2.0 * brdf(nv, towards_light, 0.6, 0.0, 0.7**2)[0]
    np.testing.assert_allclose(res.mean, expected, rtol=2e-3)
    scene.lights[0].direction = np.array([0.0, 0.0, 1.0])  # shining at the back: dark
    res = render_reference(scene, RenderSettings(4, 4, spp=4, max_bounces=1), replicates=2)
    np.testing.assert_allclose(res.mean, 0.0, atol=1e-7)


def test_shadow_rays_see_alpha_through_null_transmission():
    """volpath's shadow rays multiply eval_null_transmission: a black card of alpha a over a
    floor lit from above dims it by exactly (1 - a) for BLEND; MASK is 0 / 1 by the cutoff."""
    # every camera ray goes down to the floor without crossing the card's plane y = 1
    cam = Camera(to_world=reference_scenes.look_at((0, 0.8, 3), (0, 0, 0)), yfov=math.radians(20))
    floor = reference_scenes.quad(center=(0, 0, 0), right=(12, 0, 0), up=(0, 0, -12))  # faces +y
    card = reference_scenes.quad(center=(0, 1, 0), right=(14, 0, 0), up=(0, 0, -14), material=1)
    sun = [DirectionalLight(direction=np.array([0.0, -1.0, 0.0]), irradiance=(1, 1, 1))]
    settings = RenderSettings(8, 8, spp=16, max_bounces=1)
    grey = Material(name="floor", base_color=(0.5, 0.5, 0.5, 1), metallic=0.0, roughness=0.8)
    bare = reference_scenes.scene_of([floor], [grey], cam)
    bare.lights = sun
    unshadowed = render_reference(bare, settings, replicates=2).mean
    assert unshadowed.min() > 0.05
    for mode, alpha, transmitted in (
        (AlphaMode.BLEND, 0.3, 0.7),
        (AlphaMode.MASK, 0.3, 1.0),
        (AlphaMode.MASK, 0.7, 0.0),
    ):
        cover = Material(name="card", base_color=(0, 0, 0, alpha), alpha_mode=mode)
        scene = reference_scenes.scene_of([floor, card], [grey, cover], cam)
        scene.lights = sun
        shadowed = render_reference(scene, settings, replicates=2).mean
        np.testing.assert_allclose(shadowed, transmitted * unshadowed, rtol=1e-4, atol=1e-7)


def test_normal_map_tilts_the_shading_normal():
    """A constant tangent-space normal (0, s, s) on a +z quad with T = +x: ns = w B s + N s with
    B = w cross(N, T) = w (+y). Lit along that ns and seen head-on, the pixel is E f (ns.l) by
    the contract's formula; with the bitangent sign flipped the light grazes ns: black."""
    from scenes.model import Texture, TextureRef
    from tests.helpers.albedo_quadrature import gltf_f

    texel = np.array([128, 200, 200], dtype=np.uint8)
    n_ts = 2.0 * texel / 255.0 - 1.0
    n_ts /= np.linalg.norm(n_ts)
    ns = np.array([n_ts[0], n_ts[1], n_ts[2]])  # T = x, B = y, N = z
    px = np.concatenate([np.tile(texel, (2, 2, 1)), np.full((2, 2, 1), 255, np.uint8)], -1)
    cam = Camera(to_world=reference_scenes.look_at((0, 0, 30), (0, 0, 0)), yfov=math.radians(1.0))
    quad = reference_scenes.quad(center=(0, 0, 0), right=(2, 0, 0), up=(0, 2, 0))
    mat = Material(
        name="bumpy",
        base_color=(0.6, 0.6, 0.6, 1),
        metallic=0.0,
        roughness=0.5,
        normal_texture=TextureRef(0),
    )
    to_light = np.array([0.0, 1.0, 1.0]) / math.sqrt(2.0)
    expected = 2.0 * gltf_f(np.array([0, 0, 1.0]), to_light, ns, 0.6, 0.0, 0.5) * (ns @ to_light)
    for sign, want in ((1.0, expected), (-1.0, 0.0)):
        quad.tangents = np.tile([1.0, 0.0, 0.0, sign], (4, 1)).astype(np.float32)
        scene = reference_scenes.scene_of([quad], [mat], cam)
        scene.textures = [Texture(name="n", pixels=px, srgb=False)]
        scene.lights = [DirectionalLight(direction=-to_light, irradiance=(2, 2, 2))]
        res = render_reference(scene, RenderSettings(4, 4, spp=4, max_bounces=1), replicates=2)
        np.testing.assert_allclose(res.mean, want, rtol=1e-3, atol=1e-6)
