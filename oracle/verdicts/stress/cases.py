"""The stress battery's catalogue: one StressCase per stiff or extreme input, grouped as
the issue lists them. Data, not code: the scenes live in scenes.py, the Vulkan-only checks in
checks.py, the battery itself in battery.py. ``quick`` marks the representative CI part."""

from __future__ import annotations

from dataclasses import replace
from functools import partial

from oracle.verdicts.stress import checks as chk
from oracle.verdicts.stress import scenes as sc
from oracle.verdicts.stress.battery import EnergyCheck, StressCase
from scenes import procedural as pg
from scenes.gltf_builder import MaterialSpec

FURNACE = partial(pg.env_uniform, 16, 8, (1.0, 1.0, 1.0))
# Metal: F <= 1 (Schlick towards a base colour <= 1), height-correlated G2 <= 1 and a normalised
# GGX D: the single-scattering albedo is at most 1, and a convex sphere in a furnace shows it.
METAL_BOUND = EnergyCheck(1.0, 0.0, "metal albedo <= 1 (F <= 1, G2 <= 1, normalised D); a "
                          "convex object in a unit furnace shows its albedo", kind="at_most")
# The compact glTF BRDF's own albedo exceeds 1 for a white dielectric: 1.025 at 60 deg, 1.89 at
# 89.5 deg (docs/design.md, confirmed by the Mitsuba plugin and an independent quadrature).
DIELECTRIC_BOUND = EnergyCheck(1.89, 0.0, "the compact glTF BRDF's white-dielectric albedo is "
                               "at most 1.89 (its value at 89.5 deg, docs/design.md)",
                               kind="at_most")
# A bilinear lookup of four equal texels: weights that sum to 1 within a few float32 ulps.
CONSTANT_TOL = 4 * 2.0**-23


def _trio(name: str, env, **kw) -> object:
    return sc.spheres(name, sc.rough_trio(), env, "three spheres (diffuse, glossy metal, "
                      "plastic)", **kw)


# High-contrast maps need more samples per replicate for the same detectable bias: a 10^6 sun
# puts a rare-event highlight in the glossy sphere on both sides.
HDR_BUDGET = sc.budget(spp=128, reference_spp=256)


CASES: tuple[StressCase, ...] = (
    # ---- materials -----------------------------------------------------------------------------
    StressCase(
        "roughness_min_metal_furnace", "material",
        "white metal (base colour 1) at roughness 0, the smallest accepted (renders as 0.01), "
        "and at 0.3, in a unit furnace", ("agreement", "energy"),
        lambda: sc.spheres("s", [sc.white("mirror", 1.0, sc.ROUGH_MIN),
                                 sc.white("metal03", 1.0, 0.3)], FURNACE(), "white metal"),
        energy=METAL_BOUND, quick=True),
    StressCase(
        "roughness_one_furnace", "material", "roughness 1, metal and dielectric, in a furnace",
        ("agreement", "energy"),
        lambda: sc.spheres("s", [sc.white("metal1", 1.0, 1.0), sc.white("diel1", 0.0, 1.0)],
                           FURNACE(), "roughness 1"),
        energy=DIELECTRIC_BOUND),
    StressCase(
        "base_color_zero", "material", "base colour 0: a black metal (Schlick towards 0) and a "
        "black dielectric (specular layer only), in a furnace", ("agreement", "energy"),
        lambda: sc.spheres("s", [MaterialSpec("black_metal", (0, 0, 0, 1), metallic=1.0,
                                              roughness=0.4),
                                 MaterialSpec("black_diel", (0, 0, 0, 1), roughness=0.4)],
                           FURNACE(), "black"),
        energy=EnergyCheck(1.0, 0.0, "F <= 1 and no diffuse term: albedo <= 1",
                           kind="at_most")),
    StressCase(
        "white_dielectric_furnace", "material", "white dielectric (metallic 0, base colour 1) at "
        "roughness 0.1 and 0.5 in a unit furnace: albedo above 1 is the formula's own",
        ("agreement", "energy"),
        lambda: sc.spheres("s", [sc.white("d01", 0.0, 0.1), sc.white("d05", 0.0, 0.5)],
                           FURNACE(), "white dielectric"),
        energy=DIELECTRIC_BOUND, quick=True),
    # ---- geometry ------------------------------------------------------------------------------
    StressCase(
        "grazing_view_and_light", "geometry", "a floor seen at n.v down to ~1e-6 at the horizon, "
        "lit by a directional light at n.l = 1e-6", ("agreement",),
        lambda: sc.grazing("s", 1e-6), quick=True),
    StressCase(
        "normal_map_extreme_scale", "geometry", "normal map of nearly tangent normals at scale "
        "100: shading normals far below the geometric surface", ("agreement",),
        lambda: sc.normal_map_extreme("s", 100.0), quick=True),
    StressCase(
        "back_faces_single_sided", "geometry", "single-sided quads seen from behind: black and "
        "occluding", ("agreement",), lambda: sc.back_faces("s")),
    StressCase(
        "degenerate_triangles", "geometry", "zero-area (repeated, collinear) and sliver (1e-7 "
        "wide) triangles in a mesh", ("agreement", "vulkan_only"),
        lambda: sc.degenerate("s", False), check=chk.finite_normals,
        reason="a zero-area hit would have a NaN geometric normal, which renders black without "
        "a NaN sample: only the normal AOV shows it"),
    StressCase(
        "zero_normals_tangents", "geometry", "zero-length vertex normals and tangents (every "
        "third vertex, and whole triangles of them) beside degenerate triangles",
        ("agreement", "vulkan_only"), lambda: sc.degenerate("s", True),
        check=chk.finite_normals, reason="a NaN shading normal renders black without a NaN "
        "sample, and Mitsuba did the same: only the pass's normal AOV shows it", quick=True),
    StressCase(
        "thin_and_coincident", "geometry", "a slab 1e-5 thick and two coincident quads",
        ("agreement",), lambda: sc.thin_and_coincident("s")),
    # ---- environment ---------------------------------------------------------------------------
    StressCase(
        "env_sun_1e6_one_texel", "environment", "a one-texel sun at 10^6 times the background "
        "(dynamic range 10^6)", ("agreement",),
        lambda: _trio("s", sc.env_sun(64, 32, 1, 1e6), validate=HDR_BUDGET), quick=True),
    StressCase(
        "env_sun_1e6_few_texels", "environment", "a 3x3-texel sun at 10^6 times the background",
        ("agreement",), lambda: _trio("s", sc.env_sun(64, 32, 3, 1e6), validate=HDR_BUDGET)),
    StressCase(
        "env_all_zero", "environment", "an all-zero map (env NEE switched off): black image",
        ("energy",), lambda: _trio("s", pg.env_uniform(16, 8, (0.0, 0.0, 0.0))),
        energy=EnergyCheck(0.0, 0.0, "no light at all: every sample is exactly 0"), quick=True),
    StressCase(
        "env_constant", "environment", "a constant map (0.5): directly seen pixels exact",
        ("agreement", "energy"), lambda: _trio("s", pg.env_uniform(16, 8, (0.5, 0.5, 0.5))),
        energy=EnergyCheck(0.5, 0.5 * CONSTANT_TOL, "a directly seen constant map is its value; "
                           "bilinear weights sum to 1 within 4 ulps", region="env"),
        quick=True),
    StressCase(
        "env_tiny_1x1_1x2", "environment", "1x1, 1x2 and 2x1 maps", ("vulkan_only",),
        check=chk.tiny_env, reason="refused by the loader (below 2x2) before either renderer",
        quick=True),
    StressCase(
        "env_8k_x_4k", "environment", "an 8192x4096 map (2^25 texels) against a 64x32 map of "
        "the same smooth function", ("vulkan_only",), check=chk.env_8k,
        reason="Mitsuba's reference at 8k x 4k costs minutes and GiB for the same question; "
               "the A/B test asks whether the texel index reaches every texel"),
    StressCase(
        "env_hot_poles_and_seam", "environment", "hot texels (10^4 x a dim map) in the pole rows "
        "and on the u seam (the map turned 180 deg so that the seam is behind the camera: seen "
        "directly, its texels dominate every replicate's mean through pixel jitter alone)",
        ("agreement",), lambda: replace(_trio("s", sc.env_hot_texels(), validate=HDR_BUDGET),
                                        env_rotation_deg=180.0), quick=True),
    # ---- scale and position --------------------------------------------------------------------
    StressCase(
        "scale_1e-4", "scale", "the whole scene (camera, znear) scaled to 1e-4 units",
        ("vulkan_only",), check=chk.scale_invariance(1e-4),
        reason="Mitsuba offsets rays by (1 + max|p|) x 8.9e-5 absolute: at 1e-4 units that is "
               "most of the scene, so it is no ground truth; the pass is tested against itself "
               "at scale 1", quick=True),
    StressCase(
        "scale_1e5", "scale", "the whole scene scaled to 1e5 units (camera 1.5e6 away)",
        ("agreement", "vulkan_only"),
        lambda: sc.spheres("s", sc.rough_trio(), sc.sky(), "scale 1e5", scale=1e5, floor=True),
        check=chk.scale_invariance(1e5), reason="and against itself at scale 1"),
    StressCase(
        "offset_1e5", "scale", "three spheres on a floor 1e5 units from the origin on every "
        "axis (vertices there, float32 ulp 0.0078): ray-origin offsetting must hold",
        ("vulkan_only",), check=chk.offset_invariance(1e5),
        reason="Mitsuba's spawn_ray offsets origins by (1 + max|p|) x 8.9e-5 = 9 units at 1e5, "
               "past the spheres' contact gap (validate: Vulkan 4.5 % darker, p = 1e-30): no "
               "ground truth there; the pass is tested against the same float32 geometry at the "
               "origin", quick=True),
    # ---- accumulation and RNG ------------------------------------------------------------------
    StressCase(
        "long_accumulation_1e5", "accumulation", "10^5 frames of float32 running average, frame "
        "seed wrapping 2^32 half-way", ("vulkan_only",), check=chk.long_accumulation(100_000),
        reason="the running average and frame seed are the pass's own; Mitsuba has neither"),
    StressCase(
        "long_accumulation_1e4", "accumulation", "10^4 frames (the CI part of the 10^5 case)",
        ("vulkan_only",), check=chk.long_accumulation(10_000),
        reason="the running average and frame seed are the pass's own", quick=True),
    StressCase(
        "rng_seeds_2_31_2_32", "accumulation", "render seeds and frame seeds at 2^31 - 1, 2^31, "
        "2^32 - 1 (wrapping mid-accumulation)", ("vulkan_only",), check=chk.rng_wrap,
        reason="the seeds are the pass's own (Mitsuba's sampler seeds mean something else)",
        quick=True),
    # ---- path length, roulette, clamp ----------------------------------------------------------
    StressCase(
        "max_bounces_0", "path", "max_bounces 0: only emission and the directly seen env",
        ("agreement", "energy"), lambda: sc.open_box("s", 0.8, 0),
        energy=EnergyCheck(0.0, 0.0, "no emitter: surfaces are exactly 0 at B = 0",
                           region="surface"), quick=True),
    StressCase(
        "max_bounces_1", "path", "max_bounces 1: direct lighting only", ("agreement",),
        lambda: sc.open_box("s", 0.8, 1)),
    StressCase(
        "max_bounces_64", "path", "max_bounces 64 in a bright open box (long paths)",
        ("agreement",), lambda: sc.open_box("s", 0.9, 64), quick=True),
    StressCase(
        "roulette_low_clamp", "path", "albedo 0.02: throughput below 0.05 from bounce 2, so "
        "survival sits at its lower clamp (survivors x 20)", ("agreement",),
        lambda: sc.open_box("s", 0.02, 16, env_value=20.0)),
    StressCase(
        "roulette_high_clamp", "path", "albedo 1: throughput above 0.95, survival at its upper "
        "clamp", ("agreement",), lambda: sc.open_box("s", 1.0, 16)),
    StressCase(
        "firefly_clamp_1e-3", "path", "firefly clamp at 1e-3 (radiance ~1): a bias the battery "
        "must detect", ("agreement",), lambda: sc.open_box("s", 0.8, 4), max_clamp=1e-3,
        expected_failure=True, quick=True),
    StressCase(
        "firefly_clamp_1e-30", "path", "firefly clamp at 1e-30: every sample scaled to ~1e-30 "
        "(no NaN from the scaling)", ("agreement",), lambda: sc.open_box("s", 0.8, 4),
        max_clamp=1e-30, expected_failure=True),
)


def by_name() -> dict[str, StressCase]:
    return {c.name: c for c in CASES}
