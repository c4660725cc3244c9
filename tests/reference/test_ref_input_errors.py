"""Unsupported or broken input becomes vulkan_pt.errors.InputError, never a Mitsuba traceback."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.exporter import export_dict
from reference.xml_export import export_xml
from scenes.errors import InputError
from scenes.model import AlphaMode, Camera, EnvMap, Material, Texture, TextureRef
from scenes.settings import RenderSettings
from tests.helpers import reference_scenes

S = RenderSettings(4, 4, 1)


def base_scene():
    cam = Camera(to_world=np.eye(4), yfov=math.radians(40))
    quad = reference_scenes.quad(center=(0, 0, -3), right=(1, 0, 0), up=(0, 1, 0))
    return reference_scenes.scene_of([quad], [Material(name="m")], cam)


def tex(**kw) -> Texture:
    return Texture(name="t", pixels=np.full((2, 2, 4), 200, dtype=np.uint8), srgb=True, **kw)


def no_camera(s):
    s.camera = None


def bad_fov(s):
    s.camera.yfov = math.pi


def mixed_wrap(s):
    s.textures = [tex(wrap_s=10497, wrap_t=33071)]
    s.materials[0].base_color_texture = TextureRef(0)


def texcoord_1(s):
    s.textures = [tex()]
    s.materials[0].base_color_texture = TextureRef(0, texcoord=1)


def texture_out_of_range(s):
    s.materials[0].metallic_roughness_texture = TextureRef(3)


def normal_map_without_tangents(s):
    s.textures = [tex()]
    s.materials[0].normal_texture = TextureRef(0)


def texture_without_uvs(s):
    s.textures = [tex()]
    s.materials[0].base_color_texture = TextureRef(0)
    s.meshes[0].texcoords = None


def emissive_varying_alpha(s):
    px = np.full((2, 2, 4), 200, dtype=np.uint8)
    px[0, 0, 3] = 10
    s.textures = [Texture(name="a", pixels=px, srgb=True)]
    s.materials[0] = Material(
        name="m", emissive=(1, 1, 1), base_color_texture=TextureRef(0), alpha_mode=AlphaMode.BLEND
    )


def negative_env(s):
    s.env = EnvMap(pixels=np.full((4, 8, 3), -1.0, dtype=np.float32))


def nan_env(s):
    s.env = EnvMap(pixels=np.full((4, 8, 3), np.nan, dtype=np.float32))


def singular_instance(s):
    s.instances[0].to_world = np.diag([1.0, 0.0, 1.0, 1.0])


def bad_mesh_index(s):
    s.instances[0].mesh = 5


CASES = [
    no_camera,
    bad_fov,
    mixed_wrap,
    texcoord_1,
    texture_out_of_range,
    normal_map_without_tangents,
    texture_without_uvs,
    emissive_varying_alpha,
    negative_env,
    nan_env,
    singular_instance,
    bad_mesh_index,
]


@pytest.mark.parametrize("breaks", CASES, ids=[c.__name__ for c in CASES])
def test_bad_scene_is_an_input_error(breaks, tmp_path):
    scene = base_scene()
    export_dict(scene, S)  # the unbroken scene exports
    breaks(scene)
    with pytest.raises(InputError):
        export_dict(scene, S)
    with pytest.raises(InputError):
        export_xml(scene, S, tmp_path)


@pytest.mark.parametrize(
    "settings",
    [
        RenderSettings(0, 4, 1),
        RenderSettings(4, 4, 0),
        RenderSettings(4, 4, 1, max_bounces=-1),
        RenderSettings(4, 4, 1, seed=-3),
    ],
)
def test_bad_settings_are_input_errors(settings):
    with pytest.raises(InputError):
        export_dict(base_scene(), settings)


def test_input_error_names_the_texture_file(tmp_path):
    scene = base_scene()
    mixed_wrap(scene)
    scene.textures[0].source = tmp_path / "albedo.png"
    with pytest.raises(InputError) as info:
        export_dict(scene, S)
    assert info.value.path == tmp_path / "albedo.png" and "wrap" in info.value.problem
