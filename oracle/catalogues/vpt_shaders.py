"""The Vulkan engine's shader-level catalogue of deliberate bugs: each statistical test of its
compute kernels must reject the ones naming it.

Each entry is a :class:`~oracle.catalogues.mutation.Mutation` of a copy of the shader directory
(``file`` relative to it); ``caught_by`` names the shader checks (oracle/shader_checks/registry.py)
that must reject it; the image-level catalogue (vpt_images) adds its own entries and ids. Keep
this data, not code.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from oracle.catalogues.mutation import Mutation, mutated_copy
from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR

MUTATIONS: tuple[Mutation, ...] = (
    # ---- BRDF: specular lobe ---------------------------------------------------------------
    Mutation(
        "vndf_pdf_no_jacobian", "include/brdf.glsl",
        "return ggx_g1(alpha, wo.z) * ggx_d(alpha, h) / (4.0 * wo.z);",
        "return ggx_g1(alpha, wo.z) * oh * ggx_d(alpha, h) / wo.z;",
        "specular pdf is the VNDF density of h, without the 1 / (4 wo.h) reflection Jacobian",
        ("chi2_specular", "chi2_combined", "normalisation_specular", "normalisation_combined"),
    ),
    Mutation(
        "g1_wrong_alpha", "include/brdf.glsl",
        "float ggx_g1(float alpha, float cos_v) {\n  float a2 = alpha * alpha;",
        "float ggx_g1(float alpha, float cos_v) {\n  float a2 = alpha;",
        "Smith G1 in the specular pdf uses alpha instead of alpha^2",
        ("chi2_specular", "normalisation_specular"),
    ),
    Mutation(
        "vndf_sample_wrong_stretch", "include/brdf.glsl",
        "vec3 vh = normalize(vec3(alpha * wo.x, alpha * wo.y, wo.z));",
        "vec3 vh = normalize(vec3(wo.x, wo.y, wo.z));",
        "VNDF sampling forgets to stretch wo by alpha (samples no longer follow the pdf)",
        ("chi2_specular",),
    ),
    # ---- BRDF: diffuse lobe ----------------------------------------------------------------
    Mutation(
        "cosine_pdf_off_by_pi", "include/brdf.glsl",
        "float diffuse_pdf(vec3 wi) { return wi.z > 0.0 ? wi.z * INV_PI : 0.0; }",
        "float diffuse_pdf(vec3 wi) { return wi.z > 0.0 ? wi.z : 0.0; }",
        "cosine-hemisphere pdf misses its 1/pi",
        ("chi2_diffuse", "chi2_combined", "normalisation_diffuse", "normalisation_combined",
         "albedo_mc"),
    ),
    # ---- BRDF: lobe choice and estimator ------------------------------------------------------
    Mutation(
        "lobe_choice_inverted", "include/brdf.glsl",
        "s.specular = u_lobe < ps;",
        "s.specular = u_lobe >= ps;",
        "the sampler picks the specular lobe with probability 1 - p_spec; the pdf says p_spec",
        ("chi2_combined",),
    ),
    Mutation(
        "estimator_lobe_pdf", "include/brdf.glsl",
        "s.pdf = ps * specular_pdf(p.alpha, wo, s.wi) + (1.0 - ps) * diffuse_pdf(s.wi);",
        "s.pdf = s.specular ? specular_pdf(p.alpha, wo, s.wi) : diffuse_pdf(s.wi);",
        "p_spec not divided out: the returned pdf (and weight) is the sampled lobe's own pdf "
        "instead of the combined pdf",
        ("pointwise_pdf", "albedo_mc", "mis_continuation"),
    ),
    Mutation(
        "weight_missing_cosine", "include/brdf.glsl",
        "s.weight = brdf_eval(p, wo, s.wi) * s.wi.z / s.pdf;",
        "s.weight = brdf_eval(p, wo, s.wi) / s.pdf;",
        "the sample weight forgets the cosine",
        ("pointwise_weight", "albedo_mc"),
    ),
    # ---- BRDF: evaluation ----------------------------------------------------------------------
    Mutation(
        "fresnel_n_dot_l", "include/brdf.glsl",
        "vec3 F = fresnel_schlick(p.f0, abs(dot(wo, h)));",
        "vec3 F = fresnel_schlick(p.f0, wi.z);",
        "Fresnel evaluated at n.l instead of v.h",
        ("albedo_mitsuba",),
    ),
    Mutation(
        "vis_times_four", "include/brdf.glsl",
        "return 0.5 / (gv + gl);",
        "return 2.0 / (gv + gl);",
        "height-correlated visibility 4x too large (the 1/(4 n.l n.v) applied as 1/(n.l n.v))",
        ("albedo_bound", "albedo_mitsuba"),
    ),
    # ---- MIS ----------------------------------------------------------------------------------
    Mutation(
        "nee_mis_one_lobe", "include/env_nee.glsl",
        "float w = power_heuristic(es.pdf, brdf_pdf(bp, wo, wi));",
        "float w = power_heuristic(es.pdf, specular_pdf(bp.alpha, wo, wi));",
        "env NEE's MIS weight uses the specular lobe's pdf instead of the combined BRDF pdf",
        ("mis_nee_pdfs", "mis_weights_sum"),
    ),
    Mutation(
        "payload_pdf_one_lobe", "include/continuation.glsl",
        "c.pdf = bs.pdf;",
        "c.pdf = bs.specular ? specular_pdf(bp.alpha, wo, bs.wi) : diffuse_pdf(bs.wi);",
        "the continuation (and so the payload) carries the sampled lobe's pdf to the miss "
        "shader's MIS",
        ("mis_continuation",),
    ),
    Mutation(
        "miss_mis_swapped", "include/env_miss.glsl",
        "w = power_heuristic(ray_pdf, env_pdf(e, dir));",
        "w = power_heuristic(env_pdf(e, dir), ray_pdf);",
        "the miss shader weights the BRDF-sampled hit with the light strategy's weight",
        ("mis_weights_sum", "mis_continuation"),
    ),
    Mutation(
        "power_heuristic_naive", "include/mis.glsl",
        "  float r = b / a;\n  return 1.0 / (1.0 + r * r);",
        "  return a * a / (a * a + b * b);",
        "power heuristic as a^2 / (a^2 + b^2): overflows / underflows for extreme pdfs",
        ("mis_weights_sum",),
    ),
    # ---- environment ----------------------------------------------------------------------------
    Mutation(
        "env_pdf_no_sin_theta", "include/env.glsl",
        "return ENV_PMF(y * e.width + x) * n / (2.0 * PI * PI * sin_theta);",
        "return ENV_PMF(y * e.width + x) * n / (2.0 * PI * PI);",
        "env_pdf without the sin(theta) of the lat-long Jacobian",
        ("env_chi2_direction", "env_pdf_normalisation"),
    ),
    Mutation(
        "env_sample_pdf_no_sin_theta", "include/env.glsl",
        "s.pdf = env_pdf(e, s.dir);",
        "s.pdf = ENV_PMF(i) * float(n) / (2.0 * PI * PI);",
        "the pdf env_sample returns misses the sin(theta) of the lat-long Jacobian",
        ("env_pointwise", "mis_nee_pdfs"),
    ),
    Mutation(
        "env_u_half_texel", "include/env.glsl",
        "vec2 uv = vec2((float(x) + r_u) / float(e.width), (float(y) + r_v) / float(e.height));",
        "vec2 uv = vec2((float(x) + r_u + 0.5) / float(e.width), "
        "(float(y) + r_v) / float(e.height));",
        "sampled directions offset by half a texel in u",
        ("env_chi2_direction",),
    ),
    Mutation(
        "alias_coin_inverted", "include/env.glsl",
        "if (r_coin >= ENV_ALIAS_Q(i)) i = ENV_ALIAS_IDX(i);",
        "if (r_coin < ENV_ALIAS_Q(i)) i = ENV_ALIAS_IDX(i);",
        "alias coin compared the wrong way round",
        ("env_chi2_texel", "env_chi2_direction"),
    ),
    # ---- random numbers -----------------------------------------------------------------------
    Mutation(
        "sobol_no_gray_code", "include/random.glsl",
        "uint gray = index ^ (index >> 1);",
        "uint gray = index;",
        "Sobol points in binary instead of Gray-code order (not scipy's sequence)",
        ("sobol_exact",),
    ),
    Mutation(
        "no_temporal_scramble", "include/random.glsl",
        "+ (frame_seed - sample_index) * GOLDEN_U32",
        "+ 0u * (frame_seed - sample_index)",
        "accumulations are not decorrelated: every reset repeats the same numbers",
        ("sampler_uniformity_frames",),
    ),
    Mutation(
        "no_blue_noise_rotation", "include/random.glsl",
        "uint rotation = BLUE_NOISE(by * BLUE_NOISE_SIZE + bx)",
        "uint rotation = 0u * BLUE_NOISE(by * BLUE_NOISE_SIZE + bx)",
        "pixels are not decorrelated: every pixel draws the same Sobol point",
        ("sampler_uniformity_pixels",),
    ),
    Mutation(
        "pcg_ignores_pixel", "include/random.glsl",
        "hash_combine(hash_combine(seed_key, pixel.x), pixel.y)",
        "hash_combine(hash_combine(seed_key, 0u), 0u)",
        "the PCG sampler (and dims >= 128) ignores the pixel",
        ("sampler_uniformity_pixels",),
    ),
    Mutation(
        "unit_float_rounds_to_one", "include/random.glsl",
        "float u32_to_unit_float(uint x) { return float(x >> 8) * (1.0 / 16777216.0); }",
        "float u32_to_unit_float(uint x) { return float(x) * (1.0 / 4294967296.0); }",
        "u32 -> float through float(x) / 2^32, which rounds the top 128 values to 1.0",
        ("sampler_range",),
    ),
)

BY_NAME = {m.name: m for m in MUTATIONS}


def caught_by(check: str) -> list[Mutation]:
    """The mutations ``check`` must reject."""
    return [m for m in MUTATIONS if check in m.caught_by]


@contextmanager
def mutated_shader_dir(*mutations: Mutation, source: Path | None = None) -> Iterator[Path]:
    """A temporary copy of the shader directory (``source``; None: the built-in one) with
    ``mutations`` applied: this catalogue's entries or the image-level ones."""
    src = Path(source) if source is not None else DEFAULT_SHADER_DIR
    with mutated_copy(src, "shaders", *mutations, prefix="vpt-mutant-") as d:
        yield d
