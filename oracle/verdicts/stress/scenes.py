"""The stress battery's procedural scenes: small glTF scenes, each built to push one
input to its extreme, as SceneSpecs that `scenes.generate.write_scene` writes next to a manifest
with a `validate` budget. Sizes stay tiny (32x32 and below) so the battery fits a CI budget.

Every scene is a function of its parameters alone (no randomness), so a case's files are the
same on every run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from scenes import procedural as pg
from scenes.corpus import SceneSpec, add_camera, add_object, validate_budget
from scenes.gltf_builder import GltfBuilder, MaterialSpec
from scenes.transforms import facing

SIZE = 32  # image side of most cases
ROUGH_MIN = 0.0  # the smallest roughness the loader accepts (glTF: [0, 1]); renders as 0.01


def budget(spp: int = 16, reference_spp: int = 32, replicates: int = 16,
           width: int = SIZE, height: int = SIZE) -> dict[str, int]:
    """A stress case's `validate` budget: the same number of replicates on both sides."""
    return validate_budget(width, height, spp=spp, replicates=replicates,
                           reference_spp=reference_spp, reference_replicates=replicates)


def sky(width: int = 64, height: int = 32) -> np.ndarray:
    """A smooth, coloured sky over a dark ground (dynamic range ~30): no sun, so every case
    without its own light converges at a few spp on both sides."""
    d = pg.env_directions(width, height)
    up = np.clip(d[..., 1], -1.0, 1.0)[..., None]
    top, horizon, ground = np.array([0.3, 0.5, 1.0]), np.array([1.0, 0.9, 0.8]), 0.05
    env = np.where(up > 0, horizon + (top - horizon) * up, ground + 0.0 * up)
    return env.astype(np.float32)


def _camera(b: GltfBuilder, eye: Sequence[float], target: Sequence[float], yfov_deg: float,
            znear: float = 0.01) -> None:
    """The corpus's look-at camera for the battery's square images (aspect 1)."""
    add_camera(b, 1, 1, eye, target, yfov_deg, znear=znear)


def _spec(name: str, b: GltfBuilder, env: np.ndarray | None, description: str, *,
          max_bounces: int = 4, directional: bool | None = None,
          validate: dict[str, int] | None = None) -> SceneSpec:
    v = validate or budget()
    return SceneSpec(name, b, env, v["width"], v["height"], spp=v["spp"], max_bounces=max_bounces,
                     directional_lights=directional, tests=["stress"], description=description,
                     validate=v)


# -- materials -------------------------------------------------------------------------------------


def spheres(name: str, materials: Sequence[MaterialSpec], env: np.ndarray, description: str,
            *, scale: float = 1.0, offset: Sequence[float] = (0.0, 0.0, 0.0),
            max_bounces: int = 4, validate: dict[str, int] | None = None,
            floor: bool = False) -> SceneSpec:
    """One to four spheres in a row in front of the camera; the whole scene (camera included,
    znear with it) is scaled by ``scale`` and moved by ``offset``: a scale- and position-free
    renderer gives the same image."""
    b = GltfBuilder()
    n = len(materials)
    o = np.asarray(offset, dtype=np.float64)
    for i, m in enumerate(materials):
        mat = b.add_material(m)
        x = (i - (n - 1) / 2) * 2.2 * scale
        r = scale
        at = tuple(o + np.array([x, 0.0, 0.0]))
        add_object(b, f"sphere{i}", pg.uv_sphere(1.0), mat, translation=at, scale=(r, r, r))
    if floor:  # a floor touching the spheres: contact, where a wrong ray offset leaks or shadows
        grey = b.add_material(MaterialSpec("floor", base_color=(0.5, 0.5, 0.5, 1.0)))
        at = tuple(o + np.array([0.0, -scale, 0.0]))
        add_object(b, "floor", pg.plane(12.0, 12.0), grey, translation=at,
                scale=(scale, scale, scale))
    dist = 1.6 * max(n, 2) * scale / math.tan(math.radians(20.0))
    eye = o + np.array([0.0, 0.4 * dist if floor else 0.0, dist])
    _camera(b, eye, o, 40.0 if n > 1 else 30.0, znear=0.01 * scale)
    return _spec(name, b, env, description, max_bounces=max_bounces, validate=validate)


def baked_trio(name: str, offset: float, floor: bool = True) -> SceneSpec:
    """The three spheres (and a floor under them) with ``offset`` added to every coordinate of
    the vertices themselves, in float32, and a camera whose position is exact in float32 there.
    With ``offset`` 0 the scene is built from the same float32 vertices minus the offset (exact:
    they lie on the float32 grid of the offset), so the two scenes are one geometry, translated;
    what can differ is only the precision of hits and ray origins far from the origin."""
    b = GltfBuilder()
    big = np.float64(1e5)

    def place(mesh: pg.MeshData, shift: Sequence[float]) -> pg.MeshData:
        world = (mesh.positions.astype(np.float64) + np.asarray(shift) + big).astype(np.float32)
        pos = world.astype(np.float64) - big + offset  # exact: float32 grid points minus 1e5
        return pg.MeshData(pos.astype(np.float32), mesh.normals, mesh.uvs, mesh.tangents,
                           mesh.indices)

    for i, m in enumerate(rough_trio()):
        add_object(b, f"sphere{i}", place(pg.uv_sphere(1.0), ((i - 1) * 2.2, 0.0, 0.0)),
                b.add_material(m))
    if floor:
        grey = b.add_material(MaterialSpec("floor", base_color=(0.5, 0.5, 0.5, 1.0)))
        add_object(b, "floor", place(pg.plane(12.0, 12.0), (0.0, -1.0, 0.0)), grey)
    eye = np.array([0.0, 1.5, 9.0]) + offset  # 1e5 + 9 and 1e5 + 1.5 are exact in float32
    _camera(b, eye, np.array([0.0, -0.2, 0.0]) + offset, 40.0)
    return _spec(name, b, sky(), f"Three spheres on a floor, vertices at {offset:g} + x.")


def white(name: str, metallic: float, roughness: float) -> MaterialSpec:
    return MaterialSpec(name, base_color=(1.0, 1.0, 1.0, 1.0), metallic=metallic,
                        roughness=roughness)


# -- geometry --------------------------------------------------------------------------------------


def grazing(name: str, cos_light: float) -> SceneSpec:
    """A wide floor seen from just above it, so n.v runs from ~0.05 down to ~1e-6 towards the
    horizon, lit by a directional light at n.l = ``cos_light`` (and a sky)."""
    b = GltfBuilder()
    mat = b.add_material(MaterialSpec("floor", base_color=(0.8, 0.8, 0.8, 1.0), roughness=0.3))
    add_object(b, "floor", pg.plane(2e6, 2e6), mat)
    height = 1e-2
    _camera(b, (0.0, height, 0.0), (0.0, height - 0.05, -1.0), 8.0, znear=1e-3)
    elevation = math.asin(cos_light)
    direction = (0.0, -math.sin(elevation), -math.cos(elevation))  # along the view, grazing
    light = b.add_directional_light("sun", (1.0, 1.0, 1.0), 3.0)
    b.add_node("sun", light=light, rotation=facing(direction))
    return _spec(name, b, sky(), "A floor seen at grazing angles (n.v to ~1e-6 at the horizon) "
                 f"under a directional light at n.l = {cos_light:g}.", directional=True)


def normal_map_extreme(name: str, scale: float) -> SceneSpec:
    """A floor and a sphere with a normal map whose normals lie almost in the tangent plane,
    scaled by ``scale``: the shading normals fall far below the geometric surface."""
    b = GltfBuilder()
    px = np.zeros((4, 4, 3), dtype=np.uint8)
    px[..., 0] = np.array([[255, 0, 200, 60]] * 4, dtype=np.uint8)  # x from -1 to +1
    px[..., 1] = np.array([[128], [255], [0], [30]], dtype=np.uint8)
    px[..., 2] = 140  # z = 0.1: nearly tangent
    tex = b.add_texture("normal", px)
    mat = b.add_material(MaterialSpec("bumpy", base_color=(0.7, 0.7, 0.7, 1.0), roughness=0.4,
                                      normal_texture=tex, normal_scale=scale))
    metal = b.add_material(MaterialSpec("bumpy_metal", metallic=1.0, roughness=0.2,
                                        normal_texture=tex, normal_scale=scale))
    add_object(b, "floor", pg.plane(6.0, 6.0, uv_scale=3.0), mat, translation=(0.0, -1.0, 0.0))
    add_object(b, "sphere", pg.uv_sphere(1.0, uv_scale=(4.0, 2.0)), metal)
    _camera(b, (0.0, 0.8, 4.0), (0.0, -0.2, 0.0), 45.0)
    return _spec(name, b, sky(), f"Normal-mapped floor and sphere, normal scale {scale:g} on "
                 "nearly tangent map normals: shading normals far below the surface.")


def back_faces(name: str) -> SceneSpec:
    """Single-sided quads and a sphere seen from behind / inside: black, and still occluding."""
    b = GltfBuilder()
    grey = b.add_material(MaterialSpec("grey", base_color=(0.6, 0.6, 0.6, 1.0), roughness=0.5))
    metal = b.add_material(MaterialSpec("metal", metallic=1.0, roughness=0.1))
    q = pg.quad(1.2, 1.2)
    add_object(b, "back_quad", q, grey, translation=(-0.7, 0.0, 0.0), rotation=facing((0, 0, 1)))
    add_object(b, "back_metal", q, metal, translation=(0.7, 0.0, 0.0), rotation=facing((0, 0, 1)))
    add_object(b, "front_quad", q, grey, translation=(0.0, -1.2, -0.5))
    _camera(b, (0.0, 0.0, 3.0), (0.0, -0.2, 0.0), 60.0)
    return _spec(name, b, sky(), "Single-sided quads showing the camera their backs (black, "
                 "occluding) beside a front-facing one.")


def degenerate(name: str, zero_normals: bool) -> SceneSpec:
    """A floor of normal triangles mixed with zero-area (repeated and collinear vertices) and
    sliver triangles; with ``zero_normals`` some vertices carry zero-length normals and tangents
    (glTF requires unit normals: a loader must cope with files that break the rule)."""
    b = GltfBuilder()
    mat = b.add_material(MaterialSpec("grey", base_color=(0.7, 0.7, 0.7, 1.0), roughness=0.5))
    n = 8  # a grid of n x n quads over [-1, 1]^2 in XY
    xs = np.linspace(-1.0, 1.0, n + 1)
    pos = np.array([(x, y, 0.0) for y in xs for x in xs], dtype=np.float64)
    tris: list[tuple[int, int, int]] = []
    for j in range(n):
        for i in range(n):
            a, c = j * (n + 1) + i, (j + 1) * (n + 1) + i
            tris += [(a, a + 1, c + 1), (a, c + 1, c)]
    extra = len(pos)
    # zero-area: repeated vertex; collinear; a sliver 1e-7 wide across the grid
    sliver = np.array([(-1.0, 0.3, 1e-3), (1.0, 0.3, 1e-3), (1.0, 0.3 + 1e-7, 1e-3),
                       (-0.5, -0.5, 1e-3), (0.5, 0.5, 1e-3), (0.0, 0.0, 1e-3)])
    pos = np.concatenate([pos, sliver])
    tris += [(0, 0, 1), (extra + 3, extra + 5, extra + 4), (extra, extra + 1, extra + 2),
             (extra, extra + 2, extra + 2)]
    normals = np.tile((0.0, 0.0, 1.0), (len(pos), 1))
    tangents = np.tile((1.0, 0.0, 0.0, 1.0), (len(pos), 1))
    if zero_normals:
        normals[::3] = 0.0  # every third vertex,
        tangents[::3, :3] = 0.0
        normals[: 3 * (n + 1)] = 0.0  # and the first three rows: triangles with none at all
        tangents[: 3 * (n + 1), :3] = 0.0
    uvs = (pos[:, :2] + 1.0) / 2.0
    mesh = pg.MeshData(pos.astype(np.float32), normals.astype(np.float32),
                       uvs.astype(np.float32), tangents.astype(np.float32),
                       np.array(tris, dtype=np.uint32))
    add_object(b, "floor", mesh, mat)
    _camera(b, (0.0, -1.5, 2.5), (0.0, 0.0, 0.0), 50.0)
    what = ("zero-length normals and tangents (every third vertex and the bottom rows), "
            if zero_normals else "")
    return _spec(name, b, sky(), f"A grid with {what}zero-area and sliver triangles.")


def thin_and_coincident(name: str) -> SceneSpec:
    """A slab 1e-5 thick (two faces 1e-5 apart) and two coincident quads of one material: which
    of two coincident faces a ray hits is unspecified, so both carry the same material."""
    b = GltfBuilder()
    grey = b.add_material(MaterialSpec("grey", base_color=(0.7, 0.6, 0.5, 1.0), roughness=0.4))
    add_object(b, "slab", pg.box((1.2, 1e-5, 1.2)), grey, translation=(-0.7, 0.0, 0.0),
            rotation=facing((0.0, -0.6, -0.8)))
    q = pg.quad(1.2, 1.2)
    add_object(b, "coincident_a", q, grey, translation=(0.7, 0.0, 0.0))
    add_object(b, "coincident_b", q, grey, translation=(0.7, 0.0, 0.0))
    _camera(b, (0.0, 0.3, 3.0), (0.0, 0.0, 0.0), 50.0)
    return _spec(name, b, sky(), "A 1e-5 thick slab and two coincident quads of one material.")


# -- environment -----------------------------------------------------------------------------------


def env_sun(width: int = 64, height: int = 32, texels: int = 1, ratio: float = 1e6) -> np.ndarray:
    """Background 1 with a sun of ``texels`` x ``texels`` texels at ``ratio`` (dynamic range)."""
    env = np.ones((height, width, 3), dtype=np.float32)
    y, x = height // 3, int(width * 0.55)
    env[y:y + texels, x:x + texels] = ratio
    return env


def env_hot_texels(width: int = 64, height: int = 32, value: float = 1e4) -> np.ndarray:
    """A dim map with hot texels at the north pole row, the south pole row and on the u seam
    (columns 0 and W-1)."""
    env = np.full((height, width, 3), 0.05, dtype=np.float32)
    env[0, width // 4] = value
    env[height - 1, 3 * width // 4] = value
    env[height // 2, 0] = value
    env[height // 2 - 3, width - 1] = value
    return env


def rough_trio() -> list[MaterialSpec]:
    return [MaterialSpec("diffuse", base_color=(0.8, 0.8, 0.8, 1.0), roughness=1.0),
            MaterialSpec("glossy", metallic=1.0, roughness=0.3),
            MaterialSpec("plastic", base_color=(0.2, 0.4, 0.8, 1.0), roughness=0.5)]


# -- path length -----------------------------------------------------------------------------------


def open_box(name: str, albedo: float, max_bounces: int, env_value: float = 1.0,
             validate: dict[str, int] | None = None) -> SceneSpec:
    """The inside of a box open towards the camera, lit by a uniform env through the opening:
    paths bounce inside, so max_bounces and Russian roulette matter. ``albedo`` sets where the
    roulette's survival clamp lands (0.02: below 0.05 after two bounces; 1: above 0.95)."""
    b = GltfBuilder()
    mat = b.add_material(MaterialSpec("walls", base_color=(albedo, albedo, albedo, 1.0),
                                      roughness=1.0))
    size = (2.0, 2.0, 2.0)
    for axis, side in ((1, -1), (1, 1), (2, -1), (0, -1), (0, 1)):
        add_object(b, f"wall{axis}{side}", pg.box_face(size, axis, side, inward=True), mat)
    ball = b.add_material(white("ball", 0.0, 0.6))
    add_object(b, "ball", pg.uv_sphere(1.0), ball, translation=(0.0, -0.5, 0.0),
            scale=(0.5, 0.5, 0.5))
    _camera(b, (0.0, 0.0, 2.6), (0.0, 0.0, 0.0), 45.0)
    env = pg.env_uniform(16, 8, (env_value,) * 3)
    return _spec(name, b, env, f"Open box of albedo {albedo:g} under a uniform env, "
                 f"{max_bounces} bounces.", max_bounces=max_bounces, validate=validate)
