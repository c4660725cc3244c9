"""The scene corpus: one function per scene, each returning a SceneSpec (glTF + env + manifest).

Sizes stay at 64-128 pixels a side (the ``default`` scene is 256) so a CPU Mitsuba comparison
fits a CI budget. See scenes/README.md for what each scene isolates.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from scenes import procedural as pg
from scenes import rosetta_parameters as rp
from scenes import textures as tx
from scenes.gltf_builder import CLAMP_TO_EDGE, MIRRORED_REPEAT, REPEAT, GltfBuilder, MaterialSpec
from scenes.transforms import axis_angle, facing, look_at, trs_matrix


@dataclass
class SceneSpec:
    name: str
    gltf: GltfBuilder
    env: np.ndarray | None  # (H, W, 3) float32, Mitsuba envmap orientation
    width: int
    height: int
    spp: int
    max_bounces: int
    directional_lights: bool | None  # None: the renderer's default rule
    tests: list[str]
    description: str
    env_scale: float = 1.0
    env_rotation_deg: float = 0.0
    validate: dict[str, int] | None = None  # the CI budget of `vpt validate` (manifest schema)


# -- helpers ---------------------------------------------------------------------------------------


def _budget(width: int, height: int, *, spp: int, reference_spp: int, replicates: int = 16,
            reference_replicates: int = 16) -> dict[str, int]:
    """`vpt validate`'s CI budget: image size, then spp and replicates per side (16 a side
    unless a scene says otherwise)."""
    return {"width": width, "height": height, "spp": spp, "replicates": replicates,
            "reference_spp": reference_spp, "reference_replicates": reference_replicates}


def _camera(b: GltfBuilder, w: int, h: int, eye: Sequence[float], target: Sequence[float],
            yfov_deg: float, parent: int | None = None, znear: float = 0.01) -> int:
    cam = b.add_camera(math.radians(yfov_deg), w / h, znear=znear)
    t, r = look_at(eye, target)
    return b.add_node("camera", camera=cam, translation=t, rotation=r, parent=parent)


def _sun(b: GltfBuilder, direction: Sequence[float], color: Sequence[float],
         intensity: float) -> int:
    """Directional light whose node -Z is the propagation ``direction``."""
    light = b.add_directional_light("sun", color, intensity)
    return b.add_node("sun", light=light, rotation=facing(direction))


def _object(b: GltfBuilder, name: str, mesh: pg.MeshData, material: int,
            **node: object) -> int:
    m = b.add_mesh(name, material=material, **mesh.arrays())
    return b.add_node(name, mesh=m, **node)  # type: ignore[arg-type]


def _sphere_at(b: GltfBuilder, name: str, material: int, center: Sequence[float],
               radius: float, parent: int | None = None) -> int:
    """A unit sphere scaled by its node, so every sphere shares one set of vertex accessors."""
    return _object(b, name, pg.uv_sphere(1.0), material, translation=center,
                   scale=(radius, radius, radius), parent=parent)


# The builders other scene catalogues share (oracle/verdicts/stress/scenes.py).
validate_budget, add_camera, add_object = _budget, _camera, _object


# -- scenes ----------------------------------------------------------------------------------------


def furnace() -> SceneSpec:
    w, h = 128, 96
    b = GltfBuilder()
    group = b.add_node("spheres", translation=(0.0, 0.0, -1.0), scale=(0.5, 0.5, 0.5))
    unit = pg.uv_sphere(1.0)
    for row, metallic in enumerate((0.0, 1.0)):
        for col, rough in enumerate((0.1, 0.5, 1.0)):
            name = f"sphere_m{int(metallic)}_r{rough:.1f}"
            mat = b.add_material(MaterialSpec(name, metallic=metallic, roughness=rough))
            _object(b, name, unit, mat, translation=(2.4 * (col - 1), 1.2 - 2.4 * row, 0.0),
                    parent=group)
    _camera(b, w, h, (0, 0, 3), (0, 0, -1), 40.0)
    return SceneSpec(
        "furnace", b, pg.env_uniform(32, 16, (1.0, 1.0, 1.0)), w, h, spp=64, max_bounces=8,
        directional_lights=None, tests=["smoke", "furnace", "validate"],
        validate=_budget(64, 48, spp=32, reference_spp=64),
        description="White spheres (metallic 0 top row, 1 bottom row; roughness 0.1, 0.5, 1.0) "
                    "in a uniform white environment, nothing else: energy conservation of the "
                    "BRDF and its sampling. Spheres are children of a scaled group node.")


def cornell() -> SceneSpec:
    w, h = 128, 128
    b = GltfBuilder()
    white = b.add_material(MaterialSpec("white", base_color=(0.73, 0.73, 0.73, 1.0)))
    red = b.add_material(MaterialSpec("red", base_color=(0.63, 0.065, 0.05, 1.0)))
    green = b.add_material(MaterialSpec("green", base_color=(0.14, 0.45, 0.091, 1.0)))
    room = b.add_node("room", translation=(0.0, 1.0, 0.0))  # walls are built around the origin
    size = (2.0, 2.0, 2.0)
    for name, axis, side, mat in (("floor", 1, -1, white), ("ceiling", 1, 1, white),
                                  ("back", 2, -1, white), ("left", 0, -1, red),
                                  ("right", 0, 1, green)):  # no +Z wall: the front is open
        _object(b, name, pg.box_face(size, axis, side, inward=True), mat, parent=room)
    glossy = b.add_material(MaterialSpec("glossy_blue", base_color=(0.2, 0.3, 0.8, 1.0),
                                         roughness=0.15))
    gold = b.add_material(MaterialSpec("gold", base_color=(1.0, 0.77, 0.34, 1.0), metallic=1.0,
                                       roughness=0.25))
    _sphere_at(b, "glossy_sphere", glossy, (-0.45, 0.4, -0.3), 0.4)
    _sphere_at(b, "metal_sphere", gold, (0.45, 0.35, 0.3), 0.35)
    _sun(b, (0.3, -0.7, -1.0), (1.0, 0.95, 0.88), 4.0)
    _camera(b, w, h, (0, 1, 3.8), (0, 1, 0), 38.0)
    return SceneSpec(
        "cornell", b, None, w, h, spp=128, max_bounces=4, directional_lights=True,
        tests=["smoke", "validate", "directional"],
        # The pass's noise dominates here (3x Mitsuba's per sample): its samples tripled.
        validate=_budget(64, 64, spp=192, reference_spp=1664),
        description="Open-front Cornell box (red left, green right, single-sided walls facing "
                    "in) with a glossy dielectric and a gold sphere, lit only by a directional "
                    "light entering through the open front from above; no environment.")


def env_glossy() -> SceneSpec:
    w, h = 128, 64
    b = GltfBuilder()
    unit = pg.uv_sphere(1.0)
    for i, rough in enumerate((0.05, 0.15, 0.3, 0.5, 0.8)):
        name = f"ggx_r{rough:.2f}"
        mat = b.add_material(MaterialSpec(name, base_color=(0.95, 0.93, 0.88, 1.0),
                                          metallic=1.0, roughness=rough))
        m = trs_matrix(translation=(0.95 * (i - 2), 0.0, 0.0), scale=(0.42, 0.42, 0.42))
        _object(b, name, unit, mat, matrix=m)
    _camera(b, w, h, (0, 0.25, 4.8), (0, 0, 0), 28.0)
    return SceneSpec(
        "env_glossy", b, pg.env_sky(256, 128, sun_uv=(0.6, 0.3)), w, h, spp=128,
        max_bounces=3, directional_lights=None, tests=["validate", "env_nee"],
        validate=_budget(64, 32, spp=144, reference_spp=336),
        description="A row of metal GGX spheres, roughness 0.05 (near mirror) to 0.8, under a "
                    "sky gradient with a small sun behind the camera on the left (dynamic range "
                    "> 1e4): env importance sampling, MIS and the GGX lobe. Nodes use matrices. "
                    "The map is rotated 30 degrees about +Y and scaled by 0.75 (manifest).",
        env_rotation_deg=30.0, env_scale=0.75)


def env_rough() -> SceneSpec:
    """For the technique decomposition: every surface rough enough, and the sun broad enough,
    that light sampling alone and BRDF sampling alone each converge at a CI budget."""
    w, h = 96, 64
    b = GltfBuilder()
    unit = pg.uv_sphere(1.0)
    for i, (name, base, metallic, rough) in enumerate((
            ("diffuse_white", (0.8, 0.8, 0.8, 1.0), 0.0, 1.0),
            ("rough_copper", (0.95, 0.64, 0.54, 1.0), 1.0, 0.7),
            ("satin_red", (0.7, 0.1, 0.1, 1.0), 0.0, 0.5))):
        mat = b.add_material(MaterialSpec(name, base_color=base, metallic=metallic,
                                          roughness=rough))
        _object(b, name, unit, mat, translation=(1.1 * (i - 1), 0.0, 0.0),
                scale=(0.5, 0.5, 0.5))
    _camera(b, w, h, (0, 0.4, 3.6), (0, 0, 0), 34.0)
    sky = pg.env_sky(64, 32, sun_uv=(0.55, 0.25), sun_radius_deg=20.0, sun_radiance=6.0)
    return SceneSpec(
        "env_rough", b, sky, w, h, spp=64, max_bounces=2, directional_lights=None,
        tests=["validate", "env_nee", "technique"],
        validate=_budget(48, 32, spp=64, reference_spp=144),
        description="Three rough spheres (white diffuse, copper roughness 0.7, red dielectric "
                    "roughness 0.5) under a sky with a broad, soft sun (20 degrees): the scene "
                    "where NEE-only, BSDF-only and MIS renders of the env must all agree with "
                    "Mitsuba (vpt validate --technique).")


def alpha() -> SceneSpec:
    w, h = 128, 128
    b = GltfBuilder()
    floor = b.add_material(MaterialSpec("floor", base_color=(0.6, 0.6, 0.6, 1.0), roughness=0.9))
    _object(b, "floor", pg.plane(8.0, 8.0), floor)
    holes = b.add_texture("mask", tx.circle_holes(64, 4, 0.3, (0.9, 0.45, 0.1), (0.1, 0.5, 0.45)))
    mask = b.add_material(MaterialSpec("mask_card", base_color_texture=holes, roughness=0.8,
                                       alpha_mode="MASK", alpha_cutoff=0.5, double_sided=True))
    ramp = b.add_texture("blend", tx.alpha_gradient(64, (0.2, 0.5, 0.9), 0.15, 0.95, 0.18))
    blend = b.add_material(MaterialSpec("blend_card", base_color=(1.0, 1.0, 1.0, 0.9),
                                        base_color_texture=ramp, roughness=0.8,
                                        alpha_mode="BLEND", double_sided=True))
    _object(b, "mask_card", pg.card(1.0, 1.0), mask, translation=(-0.7, 0.0, 0.0),
            rotation=axis_angle((0, 1, 0), 10.0))
    _object(b, "blend_card", pg.card(1.0, 1.0), blend, translation=(0.7, 0.0, 0.0),
            rotation=axis_angle((0, 1, 0), -10.0))
    _sun(b, (0.6, -0.8, -0.5), (1.0, 0.96, 0.9), 3.0)
    _camera(b, w, h, (0, 2.2, 3.2), (0, 0.3, -0.5), 42.0)
    return SceneSpec(
        "alpha", b, pg.env_uniform(32, 16, (0.08, 0.09, 0.12)), w, h, spp=128, max_bounces=3,
        directional_lights=True, tests=["validate", "alpha", "directional"],
        validate=_budget(48, 48, spp=32, reference_spp=64),
        description="Two double-sided cards on a floor: MASK (checker with round holes, cutoff "
                    "0.5) and BLEND (alpha ramp 0.15-0.95 times factor 0.9, with a hole); a "
                    "directional light from the upper left casts their shadows behind them "
                    "onto the floor; dim uniform env.")


def normal_map() -> SceneSpec:
    w, h = 128, 96
    b = GltfBuilder()
    bumps = b.add_texture("normal", tx.dome_normal_map(64, 0.42, 1.0))
    floor = b.add_material(MaterialSpec("bumpy_floor", base_color=(0.7, 0.7, 0.7, 1.0),
                                        roughness=0.3, normal_texture=bumps, normal_scale=1.0))
    ball = b.add_material(MaterialSpec("bumpy_metal", base_color=(0.9, 0.9, 0.9, 1.0),
                                       metallic=1.0, roughness=0.25, normal_texture=bumps,
                                       normal_scale=0.6))
    _object(b, "floor", pg.plane(20.0, 20.0, uv_scale=40.0), floor)
    _object(b, "sphere", pg.uv_sphere(0.6, uv_scale=(8.0, 4.0)), ball,
            translation=(0.7, 0.6, -1.2))
    _camera(b, w, h, (0, 0.35, 3.2), (0, 0.3, -1.5), 40.0)
    return SceneSpec(
        "normal_map", b, pg.env_sky(128, 64, sun_uv=(0.12, 0.4), sun_radius_deg=4.0), w, h,
        spp=128, max_bounces=3, directional_lights=None,
        tests=["validate", "normal_map", "env_nee"],
        validate=_budget(64, 48, spp=240, reference_spp=224),
        description="A dome-bump normal-mapped floor seen at grazing angles and a normal-mapped "
                    "metal sphere (normal scale 0.6) under a sky with a low sun ahead-right: "
                    "tangent frames, normal-map decoding and the shading-normal consistency "
                    "rules near the horizon.")


def emissive() -> SceneSpec:
    w, h = 96, 96
    b = GltfBuilder()
    wall = b.add_material(MaterialSpec("walls", base_color=(0.7, 0.7, 0.7, 1.0)))
    floor_m = b.add_material(MaterialSpec("floor", base_color=(0.5, 0.45, 0.4, 1.0),
                                          roughness=0.7))
    size = (4.0, 3.0, 4.0)
    room = b.add_node("room", translation=(0.0, 1.5, 0.0))
    walls = pg.merge([pg.box_face(size, a, s, inward=True)
                      for a, s in ((1, 1), (0, 1), (0, -1), (2, 1), (2, -1))])
    _object(b, "walls", walls, wall, parent=room)
    _object(b, "floor", pg.box_face(size, 1, -1, inward=True), floor_m, parent=room)
    panel = b.add_material(MaterialSpec("ceiling_panel", base_color=(0.0, 0.0, 0.0, 1.0),
                                        emissive=(1.0, 0.92, 0.8), emissive_strength=6.0))
    _object(b, "ceiling_panel", pg.quad_from_frame((0, 2.98, 0), (0.6, 0, 0), (0, 0, 0.6)), panel)
    sign_tex = b.add_texture("sign", tx.stripes(32, 4, (1.0, 0.55, 0.2), (0.3, 0.6, 1.0)))
    sign = b.add_material(MaterialSpec("wall_sign", base_color=(0.0, 0.0, 0.0, 1.0),
                                       emissive=(1.0, 1.0, 1.0), emissive_strength=3.0,
                                       emissive_texture=sign_tex))
    _object(b, "wall_sign", pg.quad_from_frame((0, 1.6, -1.98), (0.7, 0, 0), (0, 0.35, 0)), sign)
    white = b.add_material(MaterialSpec("glossy_white", base_color=(0.8, 0.8, 0.8, 1.0),
                                        roughness=0.3))
    copper = b.add_material(MaterialSpec("copper", base_color=(0.95, 0.64, 0.54, 1.0),
                                         metallic=1.0, roughness=0.4))
    _sphere_at(b, "sphere", white, (-0.8, 0.5, -0.4), 0.5)
    _object(b, "block", pg.box((0.8, 0.8, 0.8)), copper, translation=(0.8, 0.4, 0.2),
            rotation=axis_angle((0, 1, 0), 25.0))
    rig = b.add_node("camera_rig", translation=(0.0, 1.4, 1.9))
    cam = b.add_camera(math.radians(70.0), w / h)
    b.add_node("camera", camera=cam, rotation=axis_angle((1, 0, 0), -8.0), parent=rig)
    return SceneSpec(
        "emissive", b, None, w, h, spp=256, max_bounces=4, directional_lights=None,
        tests=["validate", "emissive"],
        validate=_budget(64, 64, spp=112, reference_spp=128),
        description="A closed room (camera inside) lit only by a single-sided emissive ceiling "
                    "panel (factor x KHR_materials_emissive_strength 6) and a striped emissive-"
                    "texture sign on the back wall; no env, no lights. The camera is a child "
                    "of a translated rig node.")


def emitter_sides() -> SceneSpec:
    w, h = 64, 64
    b = GltfBuilder()
    # A wall close behind the panels, which every lit face sees at a large solid angle: light
    # reaches the Vulkan side only through BSDF samples, so dim corners would be rare events.
    wall_m = b.add_material(MaterialSpec("wall", base_color=(0.6, 0.6, 0.6, 1.0)))
    _object(b, "wall", pg.quad_from_frame((0, 0.5, -0.6), (1.6, 0, 0), (0, 0.8, 0)), wall_m)
    # Grey, not black, base colours: the left panel's back, facing the lit wall, reflects too.
    two = b.add_material(MaterialSpec("double_sided_emitter", base_color=(0.5, 0.5, 0.5, 1.0),
                                      emissive=(1.0, 0.7, 0.35), emissive_strength=3.0,
                                      double_sided=True))
    one = b.add_material(MaterialSpec("single_sided_emitter", base_color=(0.5, 0.5, 0.5, 1.0),
                                      emissive=(0.35, 0.7, 1.0), emissive_strength=3.0))
    panel = pg.quad_from_frame((0, 0, 0), (0.42, 0, 0), (0, 0.45, 0))  # faces +Z
    two_mesh = b.add_mesh("double_sided_panel", material=two, **panel.arrays())
    one_mesh = b.add_mesh("single_sided_panel", material=one, **panel.arrays())
    back = axis_angle((0, 1, 0), 180.0)
    # One mesh, two instances: the left shows the camera its front, the middle its back.
    b.add_node("double_sided_front", mesh=two_mesh, translation=(-1.0, 0.5, 0.0))
    b.add_node("double_sided_back", mesh=two_mesh, translation=(0.0, 0.5, 0.0), rotation=back)
    b.add_node("single_sided_back", mesh=one_mesh, translation=(1.0, 0.5, 0.0), rotation=back)
    _camera(b, w, h, (0.0, 0.6, 4.0), (0.0, 0.5, 0.0), 45.0)
    return SceneSpec(
        "emitter_sides", b, None, w, h, spp=128, max_bounces=2, directional_lights=None,
        tests=["validate", "emissive"],
        validate=_budget(48, 48, spp=112, reference_spp=976),
        description="Emitter sidedness: three emissive panels in a row in front of a grey "
                    "wall, lit only by them (no env, no lights). Left: a double-sided panel "
                    "showing the camera its front (its back lights the wall); middle: a "
                    "second instance of the same mesh turned 180 deg, showing its back, which "
                    "must emit the same radiance (glTF doubleSided); right: a single-sided "
                    "panel turned away, whose back must be black while its front lights the "
                    "wall behind it.")


def _rosetta_env(name: str, env: np.ndarray, what: str, spp: int = 16,
                 reference_spp: int = 512) -> SceneSpec:
    w, h = 128, 64
    b = GltfBuilder()
    # A small quad behind the camera, facing away: the scene has a mesh (some ray-tracing
    # backends refuse an empty acceleration structure) but no primary ray can hit it.
    backstop = b.add_material(MaterialSpec("backstop"))
    _object(b, "backstop", pg.quad(0.5, 0.5), backstop, translation=(0.0, 0.0, 4.0))
    cam = b.add_camera(math.radians(90.0), w / h)
    b.add_node("camera", camera=cam)  # identity: at the origin looking along -Z, +Y up
    return SceneSpec(
        name, b, env, w, h, spp=16, max_bounces=1, directional_lights=None,
        tests=["rosetta", "validate", "smoke"],
        validate=_budget(64, 32, spp=spp, reference_spp=reference_spp),
        description=f"{what} The camera sits at the origin looking along -Z (yfov 90 deg, "
                    "aspect 2, so about +-63 deg horizontally); nothing is in view, so the "
                    "image is the env lookup itself: the left half sees u in (0.82, 1), the "
                    "right half u in (0, 0.18), the top row v near 0.25 at the centre.")


def rosetta_env_onehot() -> SceneSpec:
    x, y = 7, 12  # u = 7.5/64 (42 deg from -Z towards +X), v = 12/31 (20 deg above horizon)
    d = pg.uv_to_direction((x + 0.5) / 64, y / 31)
    px = (0.5 + 0.5 * d[0] / -d[2] / 2.0) * 128  # yfov 90: tan(45) = 1, aspect 2
    py = (0.5 - 0.5 * d[1] / -d[2]) * 64
    return _rosetta_env(
        "rosetta_env_onehot", pg.env_onehot(64, 32, x, y, (1.0, 0.5, 0.25)),
        f"A 64x32 black env map with one texel ({x}, {y}) set to RGB (1, 0.5, 0.25): its "
        f"lookup direction ({d[0]:.3f}, {d[1]:.3f}, {d[2]:.3f}) lands near pixel "
        f"({px:.0f}, {py:.0f}), upper right (+X right, +Y up), R > G > B.",
        spp=32, reference_spp=672)


def rosetta_env_ramp() -> SceneSpec:
    return _rosetta_env(
        "rosetta_env_ramp", pg.env_ramp(64, 32),
        "A 64x32 env map with R = u and G = v (B = 0): R jumps from ~1 to ~0 at the image "
        "centre column (u = 0, the periodic seam, faces -Z) and G grows downwards.")


def rosetta_card() -> SceneSpec:
    w, h = 128, 96
    b = GltfBuilder()
    f_tex = b.add_texture("quadrant_f", tx.quadrant_f(64), CLAMP_TO_EDGE, CLAMP_TO_EDGE)
    paper = b.add_material(MaterialSpec("card", base_color_texture=f_tex))
    card = b.add_mesh("card", material=paper, **pg.quad(1.2, 1.2).arrays())
    b.add_node("card", mesh=card, translation=(-0.75, 0.45, 0.0))
    # Same mesh mirrored in x: det < 0, so glTF makes clockwise faces front and it still faces
    # the camera; it must show a mirrored "F", lit, not black.
    b.add_node("card_mirrored", mesh=card, translation=(0.75, 0.45, 0.0), scale=(-1.0, 1.0, 1.0))
    bumps = b.add_texture("domes", tx.dome_normal_map(64, 0.42, 1.0))
    grey = b.add_material(MaterialSpec("strip", base_color=(0.8, 0.8, 0.8, 1.0), roughness=0.5,
                                       normal_texture=bumps))
    # Left half: plain layout (w = +1). Right half: v mirrored, hence tangent w = -1; a correct
    # renderer shows identical domes lit from the upper left on both halves.
    left = pg.quad_from_frame((-0.8, -0.8, 0), (0.8, 0, 0), (0, 0.4, 0), (0.0, 0.0, 2.0, 1.0))
    right = pg.quad_from_frame((0.8, -0.8, 0), (0.8, 0, 0), (0, 0.4, 0), (0.0, 1.0, 2.0, 0.0))
    _object(b, "normal_strip", pg.merge([left, right]), grey)
    _sun(b, (1.0, -1.0, -1.2), (1.0, 1.0, 1.0), 2.5)
    _camera(b, w, h, (0, -0.05, 4.2), (0, -0.05, 0), 40.0)
    return SceneSpec(
        "rosetta_card", b, pg.env_uniform(16, 8, (0.25, 0.25, 0.25)), w, h, spp=64,
        max_bounces=2, directional_lights=True,
        tests=["rosetta", "validate", "normal_map", "directional"],
        validate=_budget(64, 48, spp=16, reference_spp=256),
        description="Camera / uv / winding / tangent-sign card: a quad with an asymmetric "
                    "texture (red TL, green TR, blue BL, yellow BR quadrants under a black F) "
                    "facing the camera, its x-mirrored instance to the right (negative "
                    "determinant), and below them a dome normal-mapped strip whose right half "
                    "has mirrored v and tangent w = -1; light from the upper left.")


def default() -> SceneSpec:
    w, h = 256, 256
    b = GltfBuilder()
    tiles = b.add_texture("floor_color", tx.checker(64, 2, (0.8, 0.8, 0.78), (0.35, 0.35, 0.36)))
    tile_mr = b.add_texture("floor_mr", tx.metallic_roughness_checker(64, 2, (0.35, 0.8)))
    floor = b.add_material(MaterialSpec("floor", base_color_texture=tiles, metallic=1.0,
                                        roughness=1.0, metallic_roughness_texture=tile_mr))
    _object(b, "floor", pg.plane(40.0, 40.0, uv_scale=40.0), floor)
    for name, center, radius, spec in (
        ("gold", (-1.1, 0.5, 0.0), 0.5, MaterialSpec("gold", (1.0, 0.77, 0.34, 1.0),
                                                     metallic=1.0, roughness=0.2)),
        ("red_plastic", (0.0, 0.5, -0.3), 0.5, MaterialSpec("red_plastic", (0.8, 0.08, 0.05, 1.0),
                                                            roughness=0.2)),
        ("blue_rough", (1.1, 0.5, 0.0), 0.5, MaterialSpec("blue_rough", (0.1, 0.25, 0.7, 1.0),
                                                          roughness=0.6)),
        ("mirror", (0.45, 0.25, 0.8), 0.25, MaterialSpec("mirror", (0.95, 0.95, 0.95, 1.0),
                                                         metallic=1.0, roughness=0.03)),
    ):
        _sphere_at(b, name, b.add_material(spec), center, radius)
    _camera(b, w, h, (0, 1.6, 5.5), (0, 0.45, 0), 32.0)
    return SceneSpec(
        "default", b, pg.env_sky(256, 128, sun_uv=(0.62, 0.28)), w, h, spp=256, max_bounces=4,
        directional_lights=None, tests=["default", "smoke", "validate", "env_nee"],
        # Mitsuba's noise dominates here (the sun; its independent sampler): its samples x8.
        validate=_budget(48, 48, spp=928, reference_spp=1408),
        description="The README's main scene: gold, red plastic, blue rough and mirror spheres "
                    "on a checker floor (base colour + metallicRoughness textures) under the "
                    "sky-and-sun env map.")


def texture_wrap() -> SceneSpec:
    w, h = 192, 64
    b = GltfBuilder()
    # uv in [-0.5, 1.5]: the outer ring is where the three wrap modes differ (tiled, mirrored,
    # smeared edge texels); the asymmetric "F" texture makes a wrong mode visible.
    rect = (-0.5, -0.5, 1.5, 1.5)
    for k, (label, mode) in enumerate((("repeat", REPEAT), ("clamp", CLAMP_TO_EDGE),
                                       ("mirrored", MIRRORED_REPEAT))):
        tex = b.add_texture(f"f_{label}", tx.quadrant_f(32), mode, mode)
        mat = b.add_material(MaterialSpec(f"card_{label}", base_color_texture=tex,
                                          roughness=0.6))
        _object(b, f"card_{label}", pg.quad(1.0, 1.0, rect), mat,
                translation=(1.1 * (k - 1), 0.0, 0.0))
    _camera(b, w, h, (0, 0, 2.2), (0, 0, 0), 30.0)
    return SceneSpec(
        "texture_wrap", b, pg.env_sky(64, 32, sun_uv=(0.45, 0.3), sun_radius_deg=8.0), w, h,
        spp=64, max_bounces=1, directional_lights=None, tests=["validate", "env_nee"],
        validate=_budget(48, 16, spp=176, reference_spp=112),
        description="Three cards with the quadrant-F texture at uv [-0.5, 1.5] under a sky "
                    "with a broad sun, direct lighting only (max_bounces 1): REPEAT tiles, "
                    "CLAMP_TO_EDGE smears the edge texels, MIRRORED_REPEAT mirrors the tiles.")


def instances() -> SceneSpec:
    w, h = 64, 64
    b = GltfBuilder()
    floor = b.add_material(MaterialSpec("floor", base_color=(0.6, 0.6, 0.6, 1.0), roughness=0.8))
    _object(b, "floor", pg.plane(6.0, 6.0), floor)
    glossy = b.add_material(MaterialSpec("glossy", base_color=(0.8, 0.3, 0.2, 1.0),
                                         roughness=0.25))
    # Non-uniform scale: normals must go through the inverse transpose, or the highlight and
    # the shading move.
    _object(b, "ellipsoid", pg.uv_sphere(1.0), glossy, translation=(-0.6, 0.3, 0.0),
            scale=(0.55, 0.3, 0.35), rotation=axis_angle((0, 0, 1), 20.0))
    metal = b.add_material(MaterialSpec("metal", base_color=(0.9, 0.8, 0.5, 1.0), metallic=1.0,
                                        roughness=0.35))
    # Mirrored and non-uniformly scaled at once (det < 0): clockwise faces are front.
    _object(b, "mirrored_box", pg.box((1.0, 1.0, 1.0)), metal, translation=(0.6, 0.35, 0.0),
            scale=(-0.5, 0.7, 0.4), rotation=axis_angle((0, 1, 0), 30.0))
    # Emitters in view: one by its factor alone (no strength extension), one by a texture
    # (strength 1), so both reach the image directly and through the floor.
    lamp = b.add_material(MaterialSpec("factor_emitter", base_color=(0.0, 0.0, 0.0, 1.0),
                                       emissive=(1.0, 0.9, 0.7)))
    _object(b, "factor_panel", pg.quad_from_frame((-0.7, 1.2, -1.0), (0.35, 0, 0), (0, 0.25, 0)),
            lamp)
    stripes = b.add_texture("stripes", tx.stripes(16, 4, (1.0, 0.5, 0.2), (0.2, 0.6, 1.0)))
    sign = b.add_material(MaterialSpec("texture_emitter", base_color=(0.0, 0.0, 0.0, 1.0),
                                       emissive=(1.0, 1.0, 1.0), emissive_texture=stripes))
    _object(b, "texture_panel", pg.quad_from_frame((0.7, 1.2, -1.0), (0.35, 0, 0), (0, 0.25, 0)),
            sign)
    _camera(b, w, h, (0, 1.2, 3.0), (0, 0.45, 0), 45.0)
    return SceneSpec(
        "instances", b, pg.env_uniform(16, 8, (0.3, 0.3, 0.3)), w, h, spp=64, max_bounces=2,
        directional_lights=None, tests=["validate", "emissive"],
        validate=_budget(48, 48, spp=32, reference_spp=64),
        description="Instance transforms and plain emitters: a glossy ellipsoid (non-uniform "
                    "scale, rotated) and a metal box mirrored in x and non-uniformly scaled "
                    "(negative determinant) on a floor, with two emissive panels in view, one "
                    "lit by its emissiveFactor alone, one by an emissiveTexture (no strength "
                    "extension), under a dim uniform env.")


# -- glTF features: each supported row of docs/gltf-features.md has a scene here --------------


def _grid(n: int, size: float) -> pg.MeshData:
    """An n x n-quad grid in the XY plane facing +Z, uv over [0, 1]^2 (image top at +Y)."""
    t = np.linspace(-0.5, 0.5, n + 1) * size
    x, y = np.meshgrid(t, -t)  # row 0 at the top (+Y)
    pos = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    uv = np.stack([(x.ravel() / size + 0.5), (0.5 - y.ravel() / size)], axis=1)
    idx = []
    for r in range(n):
        for c in range(n):
            a, b_, c_, d = r * (n + 1) + c, r * (n + 1) + c + 1, (r + 1) * (n + 1) + c, \
                (r + 1) * (n + 1) + c + 1
            idx += [(a, c_, d), (a, d, b_)]
    nrm = np.tile([0.0, 0.0, 1.0], (len(pos), 1))
    tan = np.tile([1.0, 0.0, 0.0, 1.0], (len(pos), 1))
    return pg.MeshData(pos.astype(np.float32), nrm.astype(np.float32), uv.astype(np.float32),
                       tan.astype(np.float32), np.asarray(idx, dtype=np.uint32))


def vertex_color() -> SceneSpec:
    w, h = 96, 64
    b = GltfBuilder()
    grid = _grid(4, 2.0)
    rainbow = np.stack([grid.uvs[:, 0], 1.0 - grid.uvs[:, 1], 0.5 + 0.0 * grid.uvs[:, 0]], 1)
    floor = b.add_material(MaterialSpec("colored_floor", roughness=0.7))
    b.add_node("floor", mesh=b.add_mesh("floor", material=floor, colors=rainbow,
                                        **grid.arrays()),
               translation=(0.0, -0.6, -0.6), rotation=axis_angle((1, 0, 0), -90.0))
    ball = pg.uv_sphere(0.45, 24, 12)
    rgba8 = np.round(255 * np.concatenate([0.5 + 0.5 * ball.normals, np.full((len(
        ball.normals), 1), 0.3)], 1)).astype(np.uint8)  # alpha 0.3, ignored: OPAQUE
    plastic = b.add_material(MaterialSpec("u8_rgba_sphere", base_color=(0.9, 0.9, 0.9, 1.0),
                                          roughness=0.35))
    b.add_node("sphere", mesh=b.add_mesh("sphere", material=plastic, colors=rgba8,
                                         encodings={"COLOR_0": (np.uint8, True)},
                                         **ball.arrays()), translation=(-0.6, -0.15, -0.4))
    card = _grid(3, 0.9)
    fade = np.concatenate([np.tile([1.0, 0.55, 0.2], (len(card.uvs), 1)),
                           0.15 + 0.85 * card.uvs[:, :1]], 1)
    rgba16 = np.round(65535 * fade).astype(np.uint16)
    checks = b.add_texture("checker", tx.checker(16, 4, (1.0, 1.0, 1.0), (0.3, 0.3, 0.3)))
    blend = b.add_material(MaterialSpec("u16_rgba_blend_card", base_color_texture=checks,
                                        roughness=0.6, alpha_mode="BLEND", double_sided=True))
    b.add_node("card", mesh=b.add_mesh("card", material=blend, colors=rgba16,
                                       encodings={"COLOR_0": (np.uint16, True)},
                                       **card.arrays()),
               translation=(0.55, -0.1, 0.0), rotation=axis_angle((0, 1, 0), -15.0))
    _sun(b, (0.4, -0.8, -0.6), (1.0, 0.97, 0.92), 2.5)
    _camera(b, w, h, (0, 0.5, 2.6), (0, -0.2, -0.3), 40.0)
    return SceneSpec(
        "vertex_color", b, pg.env_uniform(16, 8, (0.25, 0.27, 0.3)), w, h, spp=64,
        max_bounces=3, directional_lights=True, tests=["validate", "gltf_features"],
        validate=_budget(48, 32, spp=32, reference_spp=144),
        description="COLOR_0 multiplying base colour: float RGB on a floor grid, normalized "
                    "unsigned byte RGBA on an opaque sphere (its alpha 0.3 must be ignored), "
                    "normalized unsigned short RGBA on a BLEND card whose vertex alpha ramps "
                    "0.15-1 and multiplies a checker texture; sun and dim uniform env.")


def texcoord_transform() -> SceneSpec:
    w, h = 96, 64
    b = GltfBuilder()
    letters = b.add_texture("quadrant_f", tx.quadrant_f(32), CLAMP_TO_EDGE, CLAMP_TO_EDGE)
    checks = b.add_texture("checker", tx.checker(16, 2, (0.9, 0.8, 0.2), (0.1, 0.3, 0.8)),
                           MIRRORED_REPEAT, MIRRORED_REPEAT)
    mr = b.add_texture("mr", tx.metallic_roughness_checker(16, 2, (0.2, 0.9)))
    bumps = b.add_texture("normal", tx.dome_normal_map(32, 0.42, 1.0))
    transform = {"KHR_texture_transform": {"offset": [0.2, -0.1], "rotation": 0.5,
                                           "scale": [1.3, 0.8]}}
    uv1_card = b.add_material(MaterialSpec(
        "uv1_transformed_clamp", base_color_texture=letters, roughness=0.8,
        texture_info={"baseColorTexture": {"texCoord": 1, "extensions": transform}}))
    card = pg.quad(1.0, 1.0)
    uv1 = np.ascontiguousarray(card.uvs[:, ::-1])  # TEXCOORD_1: u and v swapped
    b.add_node("uv1_card", mesh=b.add_mesh("uv1_card", material=uv1_card, uvs1=uv1,
                                           **card.arrays()), translation=(-0.6, 0.0, 0.0))
    mirrored = b.add_material(MaterialSpec(
        "mirrored_scaled", base_color_texture=checks, metallic_roughness_texture=mr,
        metallic=1.0, roughness=1.0, normal_texture=bumps, normal_scale=0.8,
        texture_info={
            "baseColorTexture": {"extensions": {"KHR_texture_transform": {
                "scale": [2.5, 1.5], "offset": [-0.25, 0.0]}}},
            "metallicRoughnessTexture": {"extensions": {"KHR_texture_transform": {
                "rotation": 0.785398}}},
            "normalTexture": {"texCoord": 1, "extensions": {"KHR_texture_transform": {
                "scale": [2.0, 2.0]}}}}))
    card2 = pg.quad(1.0, 1.0)
    b.add_node("mirrored_card", mesh=b.add_mesh("mirrored_card", material=mirrored,
                                                uvs1=card2.uvs * 0.5, **card2.arrays()),
               translation=(0.6, 0.0, 0.0), rotation=axis_angle((0, 1, 0), -20.0))
    _sun(b, (0.2, -0.5, -1.0), (1.0, 0.97, 0.92), 2.0)
    _camera(b, w, h, (0, 0.1, 2.2), (0, 0.0, 0.0), 40.0)
    return SceneSpec(
        "texcoord_transform", b, pg.env_sky(64, 32, sun_uv=(0.55, 0.3)), w, h, spp=64,
        max_bounces=2, directional_lights=True, tests=["validate", "gltf_features"],
        validate=_budget(48, 32, spp=448, reference_spp=768),
        description="Texture coordinates: a card whose base colour reads TEXCOORD_1 (u and v "
                    "swapped) through KHR_texture_transform (offset, rotation 0.5, scale) with "
                    "CLAMP_TO_EDGE, and a metal card with a MIRRORED_REPEAT checker scaled and "
                    "offset, a rotated metallicRoughness texture and a normal map on TEXCOORD_1 "
                    "scaled 2x; sun and sky.")


def gltf_encodings() -> SceneSpec:
    w, h = 64, 64
    b = GltfBuilder()
    # Scene 0, never shown: a bright emissive wall. The file's `scene` is 1.
    glow = b.add_material(MaterialSpec("decoy_glow", emissive=(1.0, 0.0, 1.0)))
    decoy = _object(b, "decoy_wall", pg.quad(10.0, 10.0), glow, translation=(0, 0, 2))
    # KHR_mesh_quantization: positions as normalized shorts, normals as normalized bytes,
    # texture coordinates as normalized unsigned bytes (core).
    ball = pg.uv_sphere(1.0, 24, 12)
    q_pos = np.round(ball.positions * 32767).astype(np.int16)
    q_nrm = np.round(ball.normals * 127).astype(np.int8)
    q_uv = np.round(np.clip(ball.uvs, 0, 1) * 255).astype(np.uint8)
    b.use_extension("KHR_mesh_quantization")
    marble = b.add_texture("stripes", tx.stripes(16, 4, (0.9, 0.9, 0.85), (0.6, 0.2, 0.1)))
    quant = b.add_material(MaterialSpec("quantized", base_color_texture=marble, roughness=0.4))
    qmesh = b.add_mesh("quantized_sphere", q_pos, ball.indices, quant, normals=q_nrm, uvs=q_uv,
                       encodings={"POSITION": (np.int16, True), "NORMAL": (np.int8, True),
                                  "TEXCOORD_0": (np.uint8, True)})
    # A matrix node (scale 0.5, moved left) parents a TRS node (rotated, moved up).
    group = b.add_node("matrix_group", matrix=trs_matrix(translation=(-0.7, 0.0, 0.0),
                                                         scale=(0.5, 0.5, 0.5)))
    b.add_node("quantized_sphere", mesh=qmesh, translation=(0.0, 0.4, 0.0),
               rotation=axis_angle((1, 0, 0), 30.0), parent=group)
    # Sparse accessor: a grid whose centre vertices the sparse values push towards the viewer.
    grid = _grid(4, 1.2)
    sparse_idx = [6, 7, 8, 11, 12, 13, 16, 17, 18]
    bump = grid.positions[sparse_idx] + np.float32([0.0, 0.0, 0.25])
    bump[4, 2] += 0.2  # the centre vertex higher still
    clay = b.add_material(MaterialSpec("sparse_clay", base_color=(0.3, 0.6, 0.8, 1.0),
                                       roughness=0.6, double_sided=True))
    gmesh = b.add_mesh("sparse_grid", grid.positions, grid.indices, clay, uvs=grid.uvs,
                       tangents=grid.tangents)  # no NORMAL: the loader's smooth normals
    b.add_sparse(b.mesh_accessor(gmesh, "POSITION"), sparse_idx, bump)
    sparse_node = b.add_node("sparse_grid", mesh=gmesh, translation=(0.55, 0.0, 0.0),
                             rotation=axis_angle((0, 1, 0), -25.0))
    b.set_scenes([[decoy], [group, sparse_node]], default=1)
    return SceneSpec(
        "gltf_encodings", b, None, w, h, spp=64, max_bounces=3, directional_lights=None,
        tests=["validate", "gltf_features", "defaults"],
        validate=_budget(48, 48, spp=32, reference_spp=64),
        description="Encodings and defaults: no camera and no light (framed automatically from "
                    "+Z, lit by the built-in uniform environment), two glTF scenes with `scene` "
                    "1 chosen (scene 0 is a magenta emissive wall), a KHR_mesh_quantization "
                    "sphere (normalized short positions, byte normals, unsigned byte uvs) under "
                    "a matrix node and a TRS node, and a grid whose POSITION accessor has "
                    "sparse substitutions (its middle pushed forward).")


# -- Rosetta conventions: closed-form answers for what the loader decides ----------------------
# Each scene is six emissive panels in front of a camera at the origin (no environment, no
# light, base colours black, max_bounces 0: a panel's 4 % specular would otherwise mirror the
# others' emission), laid out by scenes/rosetta_parameters.py; the Vulkan replicates are tested
# against the closed forms of oracle/verdicts/loader/closed_forms.py, not against Mitsuba (both
# read the scene through this loader, so no comparison of the two can see a convention it gets
# wrong).


def _convention_scene(name: str, b: GltfBuilder, what: str) -> SceneSpec:
    cam = b.add_camera(rp.YFOV, rp.WIDTH / rp.HEIGHT)
    b.add_node("camera", camera=cam)  # identity: at the origin looking along -Z, +Y up
    return SceneSpec(
        name, b, None, rp.WIDTH, rp.HEIGHT, spp=16, max_bounces=0, directional_lights=None,
        tests=["rosetta", "closed_form", "gltf_features"],
        description=f"{what} Camera at the origin looking along -Z, yfov 90 deg, aspect 1.5; "
                    "six panels in a 3 x 2 grid of 32-pixel cells, lit by nothing but their "
                    "own emission; each pixel's value is known in closed form "
                    "(oracle/verdicts/loader/closed_forms.py).")


def _emitter(b: GltfBuilder, name: str, emission: Sequence[float], **extra: object) -> int:
    return b.add_material(MaterialSpec(name, base_color=(0.0, 0.0, 0.0, 1.0), roughness=1.0,
                                       emissive=tuple(emission), **extra))  # type: ignore[arg-type]


def rosetta_texture_transform() -> SceneSpec:
    b = GltfBuilder()
    grid = b.add_texture("grid", rp.grid_texture())
    card = pg.quad(1.0, 1.0)
    params = (rp.TT_OFFSET, rp.TT_ROTATION, rp.TT_SCALE, rp.TT_EXAMPLE, rp.TT_ALL,
              rp.TT_TEXCOORD)
    for panel, ext in zip(rp.LAYOUT["rosetta_texture_transform"], params, strict=True):
        mat = _emitter(b, panel.name, (1.0, 1.0, 1.0), emissive_texture=grid, texture_info={
            "emissiveTexture": {"texCoord": 0, "extensions": {"KHR_texture_transform": ext}}})
        uvs1 = np.ascontiguousarray(np.c_[1.0 - card.uvs[:, 0], card.uvs[:, 1]])
        mesh = b.add_mesh(panel.name, material=mat, uvs1=uvs1 if "texCoord" in ext else None,
                          **card.arrays())
        b.add_node(panel.name, mesh=mesh, translation=panel.world_centre())
    return _convention_scene(
        "rosetta_texture_transform", b,
        "KHR_texture_transform on an emissive 4 x 4 grid of colours (REPEAT): offset alone, "
        "rotation alone, anisotropic scale alone (top row); the extension's own example "
        "(offset (0, 1), rotation pi/2, scale 0.5: the lower-left quadrant turned clockwise), "
        "all three with anisotropic scale (T R S, not T S R), and the extension's texCoord 1 "
        "overriding the textureInfo's 0 (TEXCOORD_1 = (1 - u, v)).")


def rosetta_materials() -> SceneSpec:
    b = GltfBuilder()
    card = pg.quad(1.0, 1.0)
    back_card = pg.quad(2.0, 2.0)  # at z = -2 it covers the same 32-pixel cell
    p = rp.cells("rosetta_materials")
    grey = b.add_texture("grey", np.full((4, 4, 3), rp.GREY_SRGB, np.uint8))

    def put(name: str, mat: int, mesh: pg.MeshData = card, depth: float = 1.0,
            **node: object) -> None:
        x, y, _ = p[name].world_centre()
        _object(b, f"{name}_{depth:g}", mesh, mat, translation=(x * depth, y * depth, -depth),
                **node)

    put("strength", _emitter(b, "strength", rp.EMISSIVE_FACTOR,
                             emissive_strength=rp.EMISSIVE_STRENGTH))
    put("emissive_srgb", _emitter(b, "emissive_srgb", (1.0, 1.0, 1.0), emissive_texture=grey))
    behind = _emitter(b, "behind", rp.MASK_BEHIND)
    for name, alpha in (("mask_default_cut", rp.MASK_ALPHA_BELOW),
                        ("mask_at_cutoff", rp.MASK_ALPHA_AT)):
        front = b.add_material(MaterialSpec(name, base_color=(0.0, 0.0, 0.0, alpha),
                                            emissive=rp.MASK_FRONT, alpha_mode="MASK",
                                            alpha_cutoff=None))  # the default is tested
        put(name, front)
        put(name, behind, back_card, depth=2.0)
    turned = axis_angle((0, 1, 0), 180.0)  # facing -Z: the camera sees its back
    put("single_sided_back", _emitter(b, "single_sided", rp.SIDES_EMISSION), rotation=turned)
    put("double_sided_back", _emitter(b, "double_sided", rp.SIDES_EMISSION, double_sided=True),
        rotation=turned)
    return _convention_scene(
        "rosetta_materials", b,
        "Material conventions on emissive panels: emissive factor times "
        "KHR_materials_emissive_strength; an sRGB-decoded uniform emissive texture; two MASK "
        "panels without alphaCutoff (default 0.5) in front of a second emitter, alpha 0.45 "
        "(cut: the emitter behind shows) and alpha 0.5 (kept); the back of a panel without "
        "doubleSided (black) and of one with doubleSided true (emitting).")


def rosetta_geometry() -> SceneSpec:
    b = GltfBuilder()
    p = rp.cells("rosetta_geometry")
    glow = {name: _emitter(b, name, rp.GEOMETRY_EMISSION[name]) for name in p}
    x, y, z = p["trs"].world_centre()
    _object(b, "trs", pg.quad(1.0, 1.0), glow["trs"], translation=(x, y, z),
            rotation=axis_angle((0, 0, 1), 90.0), scale=rp.TRS_SCALE)
    # KHR_mesh_quantization: normalized unsigned byte positions from the cell's lower left.
    b.use_extension("KHR_mesh_quantization")
    e = rp.U8_EXTENT
    u8 = np.array([[0, e, 0], [e, e, 0], [0, 0, 0], [e, 0, 0]], np.uint8)  # TL, TR, BL, BR
    quad = pg.quad(1.0, 1.0)
    mesh = b.add_mesh("u8_positions", u8, quad.indices, glow["u8_positions"],
                      normals=quad.normals, encodings={"POSITION": (np.uint8, True)})
    x, y, z = p["u8_positions"].world_centre()
    b.add_node("u8_positions", mesh=mesh, translation=(x - 0.5, y - 0.5, z))
    # Sparse: the left half of the cell, its right vertices substituted further right.
    half = pg.quad_from_frame((-0.25, 0, 0), (0.25, 0, 0), (0, 0.5, 0))
    mesh = b.add_mesh("sparse", half.positions, half.indices, glow["sparse"],
                      normals=half.normals)
    moved = half.positions[list(rp.SPARSE_INDICES)].copy()
    moved[:, 0] = rp.SPARSE_X
    b.add_sparse(b.mesh_accessor(mesh, "POSITION"), rp.SPARSE_INDICES, moved)
    b.add_node("sparse", mesh=mesh, translation=p["sparse"].world_centre())
    x, y, z = p["matrix"].world_centre()
    _object(b, "matrix", pg.quad(1.0, 1.0), glow["matrix"],
            matrix=trs_matrix(translation=(x - 0.25, y, z), scale=(0.5, 1.0, 1.0)))
    parent = b.add_node("hierarchy_parent", translation=p["hierarchy"].world_centre(),
                        rotation=axis_angle((0, 0, 1), 90.0))
    _object(b, "hierarchy_child", pg.quad(0.5, 0.5), glow["hierarchy"],
            translation=(0.0, 0.25, 0.0), parent=parent)
    x, y, _ = p["camera_yfov"].world_centre()
    _object(b, "camera_yfov", pg.quad(2.0, 2.0), glow["camera_yfov"],
            translation=(2 * x, 2 * y, -2.0))
    return _convention_scene(
        "rosetta_geometry", b,
        "Geometry conventions on emissive rectangles: a unit quad under TRS (rotation 90 deg "
        "about +Z, scale (1, 0.5, 1): 0.5 wide and 1 tall), normalized unsigned byte positions "
        "(KHR_mesh_quantization, c / 255), a POSITION accessor whose sparse substitution moves "
        "two vertices, a column-major node matrix, a child translated under a rotated parent "
        "(world = parent x child), and a 2 x 2 quad at z = -2 filling its cell exactly.")


SCENES: list[Callable[[], SceneSpec]] = [
    furnace, cornell, env_glossy, env_rough, alpha, normal_map, emissive, emitter_sides,
    rosetta_env_onehot, rosetta_env_ramp, rosetta_card, default, texture_wrap, instances,
    vertex_color, texcoord_transform, gltf_encodings,
    rosetta_texture_transform, rosetta_materials, rosetta_geometry,
]


# -- what the pass loops over: light count and ray length (the coverage rows "directional lights
# >= 2" and "scene extent > 10^3 units"). No other validate scene has two directional lights or
# an occluder farther than a few units from what it shadows.


def two_suns() -> SceneSpec:
    w, h = 64, 64
    b = GltfBuilder()
    white = b.add_material(MaterialSpec("white", base_color=(0.8, 0.8, 0.8, 1.0), roughness=0.7))
    glossy = b.add_material(MaterialSpec("glossy", base_color=(0.7, 0.7, 0.7, 1.0),
                                         roughness=0.3))
    _object(b, "floor", pg.plane(6.0, 6.0), white)
    _sphere_at(b, "sphere", glossy, (-0.6, 0.6, 0.2), 0.6)
    _object(b, "block", pg.box((0.6, 1.2, 0.6)), white, translation=(0.8, 0.6, -0.4))
    # different directions and colours: each light's shadows and tint are its own
    _sun(b, (0.6, -0.75, -0.3), (1.0, 0.7, 0.4), 3.0)
    _sun(b, (-0.7, -0.5, 0.5), (0.3, 0.5, 1.0), 2.0)
    _camera(b, w, h, (0.0, 3.0, 4.5), (0.0, 0.4, 0.0), 40.0)
    return SceneSpec(
        "two_suns", b, None, w, h, spp=64, max_bounces=2, directional_lights=True,
        tests=["smoke", "directional", "validate"],
        validate=_budget(32, 32, spp=32, reference_spp=64),
        description="Two directional lights of different directions and colours (warm from "
                    "the right front, cool from the left back) over a floor, a glossy sphere "
                    "and a block, no environment: each light's own shadows and tint are "
                    "judged, so a light loop that reads one light's data for another fails.")


def far_shadow() -> SceneSpec:
    w, h = 96, 64
    b = GltfBuilder()
    ground = b.add_material(MaterialSpec("ground", base_color=(0.7, 0.7, 0.7, 1.0),
                                         roughness=0.8))
    wall = b.add_material(MaterialSpec("wall", base_color=(0.5, 0.4, 0.3, 1.0), roughness=0.8))
    _object(b, "ground", pg.plane(3000.0, 3000.0), ground)
    # A wall 400 units high, lit at a low angle from -X: its shadow reaches ~800 units across
    # the ground, and shadow rays from there meet it after up to ~900 units.
    _object(b, "wall", pg.box((20.0, 400.0, 1200.0)), wall, translation=(0.0, 200.0, 0.0))
    _sun(b, (1.0, -0.5, 0.0), (1.0, 0.95, 0.9), 3.0)
    _camera(b, w, h, (1400.0, 700.0, 0.0), (500.0, 0.0, 0.0), 50.0)
    return SceneSpec(
        "far_shadow", b, None, w, h, spp=64, max_bounces=2, directional_lights=True,
        tests=["smoke", "directional", "validate"],
        validate=_budget(32, 24, spp=32, reference_spp=64),
        description="A 3000-unit ground and a 400-unit wall under a low sun, no environment: "
                    "the wall's shadow spans hundreds of units, so a shadow ray cut short "
                    "(anywhere below ~900 units) lights ground that must be dark.")


SCENES.extend([two_suns, far_shadow])
