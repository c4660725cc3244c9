"""Two image-level defects in what the pass loops over, written from outside the catalogue's
first draft and passing the whole verdict until scenes reached them: the light loop reading the
first light's direction for every light, and shadow rays stopped at 50 units. Entries as in
:mod:`oracle.catalogues.vpt_images` (merged into its IMAGE_MUTATIONS), ``caught_by`` the
corpus scenes `vpt validate` must reject them on."""

from __future__ import annotations

from oracle.catalogues.mutation import Mutation

LIGHT_MUTATIONS: tuple[Mutation, ...] = (
    Mutation(
        "directional_lights_share_first_direction", "include/directional_nee.glsl",
        "vec3 l = -DIRECTIONAL_LIGHT(i).direction.xyz;",
        "vec3 l = -DIRECTIONAL_LIGHT(0u).direction.xyz;",
        "every directional light is given the first light's direction (its own colour kept)",
        ("validate:two_suns",)),
    Mutation(
        "shadow_ray_cut_at_50", "closesthit.rchit",
        "traceRayEXT(tlas, flags, 0xFF, 0, 1, 1, origin, T_MIN, dir, T_MAX, 1);",
        "traceRayEXT(tlas, flags, 0xFF, 0, 1, 1, origin, T_MIN, dir, 50.0, 1);",
        "shadow rays stop at 50 units: an occluder farther away no longer shadows",
        ("validate:far_shadow",)),
)
