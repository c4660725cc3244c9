"""The gltf_pbr plugin: sample / eval / pdf agree, its sampler matches its pdf (chi2), the
formula is the contract's, sidedness, the direction test and alpha behave as documented."""

from __future__ import annotations

import math

import drjit as dr
import mitsuba as mi
import numpy as np
import pytest
from mitsuba.chi2 import ChiSquareTest, SphericalDomain

from oracle.stats.corrections import sidak
from reference import gltf_bsdf
from reference.bsdf_probe import Probe, bsdf_from, chi2_functions, direction, uniform_samples
from reference.exporter import _bitmap_texture
from reference.gltf_bsdf import GltfPbrBSDF
from tests.helpers.albedo_quadrature import gltf_f

N = 200_000
CHI2_CASES = [  # (roughness, metallic, incidence theta in degrees)
    (0.2, 1.0, 40.0),
    (0.5, 0.0, 20.0),
    (0.5, 1.0, 70.0),
    (1.0, 0.3, 50.0),
]


def params(roughness=0.5, metallic=0.0, **kw) -> dict:
    return {
        "roughness": roughness,
        "metallic": metallic,
        "base_color_r": 0.8,
        "base_color_g": 0.5,
        "base_color_b": 0.2,
        **kw,
    }


def np_(x) -> np.ndarray:
    return np.array(x, dtype=np.float64)


def unit(x: float, y: float, z: float) -> mi.Vector3f:
    n = math.sqrt(x * x + y * y + z * z)
    return mi.Vector3f(x / n, y / n, z / n)


@pytest.mark.parametrize("roughness,metallic", [(0.3, 0.0), (0.7, 1.0), (0.0, 0.5)])
def test_eval_is_the_contract_formula(roughness, metallic):
    p = params(roughness, metallic)
    probe = Probe(bsdf_from(p), direction(35.0, 10.0))
    v = np.array(direction(35.0, 10.0))
    for theta, phi in [(10.0, 200.0), (50.0, 120.0), (80.0, 0.0), (34.0, 190.0)]:
        wl = np.array(direction(theta, phi))
        value, _ = probe.eval_pdf(mi.Vector3f(*[float(x) for x in wl]))
        f = gltf_f(v, wl, np.array([0, 0, 1.0]), (0.8, 0.5, 0.2), metallic, roughness)
        expected = f * wl[2]
        np.testing.assert_allclose(np_(value)[:, 0], expected, rtol=2e-4, atol=1e-7)


@pytest.mark.parametrize("roughness,metallic,theta", CHI2_CASES)
def test_weight_is_eval_over_pdf(roughness, metallic, theta):
    probe = Probe(bsdf_from(params(roughness, metallic)), direction(theta, 30.0))
    s1, s2 = uniform_samples(N, seed=1)
    bs, weight, wo = probe.sample(s1, s2)
    value, pdf = probe.eval_pdf(wo)
    ok = np_(bs.pdf) > 0
    assert ok.mean() > 0.8
    np.testing.assert_allclose(np_(pdf)[ok], np_(bs.pdf)[ok], rtol=1e-4)
    np.testing.assert_allclose(
        np_(weight)[:, ok], np_(value)[:, ok] / np_(pdf)[ok], rtol=1e-4, atol=1e-6
    )
    assert np.all(np_(weight)[:, ~ok] == 0)


def pdf_integral_check(probe: Probe, pdf_scale: float = 1.0, n: int = 1_000_000):
    """MC over the sphere: the integral of pdf must equal P(a sample is valid) (<= 1: the rest
    fail the direction test). Both sides are estimates: 6 sigma of the combined error."""
    _, s2 = uniform_samples(n, seed=2)
    d = mi.warp.square_to_uniform_sphere(s2)
    integrand = np_(probe.pdf(d)) * 4 * math.pi * pdf_scale
    integral, err = integrand.mean(), integrand.std() / math.sqrt(n)
    s1, s2 = uniform_samples(n, seed=3)
    bs, _, _ = probe.sample(s1, s2)
    valid = (np_(bs.pdf) > 0).mean()
    tol = 6 * math.hypot(err, math.sqrt(valid * (1 - valid) / n))
    return abs(integral - valid) < tol, integral, err


@pytest.mark.parametrize("roughness,metallic,theta", CHI2_CASES)
def test_pdf_integrates_to_the_valid_sample_fraction(roughness, metallic, theta):
    probe = Probe(bsdf_from(params(roughness, metallic)), direction(theta, 0.0))
    ok, integral, err = pdf_integral_check(probe)
    assert ok and 0.8 < integral <= 1.0 + 6 * err, (integral, err)


def test_pdf_integral_check_rejects_a_scaled_pdf():
    probe = Probe(bsdf_from(params(1.0, 0.3)), direction(50.0, 0.0))
    assert not pdf_integral_check(probe, pdf_scale=0.97)[0]


def run_chi2(probe: Probe, pdf_scale: float = 1.0) -> ChiSquareTest:
    sample_func, pdf_func = chi2_functions(probe, pdf_scale)
    chi2 = ChiSquareTest(
        SphericalDomain(),
        sample_func,
        pdf_func,
        sample_dim=3,
        sample_count=1_000_000,
        res=101,
        ires=16,
    )
    chi2.run(0.01, test_count=len(CHI2_CASES), quiet=True)
    return chi2


@pytest.mark.parametrize("roughness,metallic,theta", CHI2_CASES)
def test_chi2_sampler_matches_pdf(roughness, metallic, theta):
    probe = Probe(bsdf_from(params(roughness, metallic)), direction(theta, 20.0))
    chi2 = run_chi2(probe)
    assert chi2.p_value is not None and not chi2.fail, chi2.messages
    assert chi2.p_value > sidak(0.01, len(CHI2_CASES)), chi2.messages


def test_chi2_rejects_a_scaled_pdf():
    probe = Probe(bsdf_from(params(0.5, 0.0)), direction(20.0, 20.0))
    assert run_chi2(probe, pdf_scale=0.8).p_value < 1e-6


class _NoJacobian(GltfPbrBSDF):
    """A deliberately broken pdf: the half-vector -> direction Jacobian 1 / (4 l.h) is missing."""

    @staticmethod
    def _lobe_pdfs(v_loc, l_loc, distr):
        h = dr.normalize(v_loc + l_loc)
        pdf_spec = dr.select(dr.dot(l_loc, h) > 0.0, distr.pdf(v_loc, h), 0.0)
        return pdf_spec, dr.maximum(l_loc.z, 0.0) * dr.inv_pi


def test_chi2_rejects_a_missing_jacobian():
    mi.register_bsdf("gltf_pbr_nojacobian", lambda props: _NoJacobian(props))
    probe = Probe(bsdf_from(params(0.5, 1.0), plugin="gltf_pbr_nojacobian"), direction(40.0, 20.0))
    chi2 = run_chi2(probe)
    assert chi2.fail or chi2.p_value < 1e-6


# ------------------------------------------------------------------ sidedness and normals


def test_single_sided_is_black_from_behind_and_double_sided_flips():
    wi_back = [0.3, 0.1, -0.9]  # the viewer is below the plane (ng = +z)
    l_back = unit(-0.2, 0.3, -0.8)
    one = Probe(bsdf_from(params(0.5, 0.0)), wi_back)
    two = Probe(bsdf_from(params(0.5, 0.0, double_sided=True)), wi_back)
    s1, s2 = uniform_samples(1000, seed=4)
    assert np.all(np_(one.eval_pdf(l_back)[0]) == 0)
    assert np.all(np_(one.sample(s1, s2)[1]) == 0)
    value, pdf = two.eval_pdf(l_back)
    assert np.all(np_(value) > 0) and np.all(np_(pdf) > 0)
    # the double-sided material from behind equals the front view mirrored through the plane
    front = Probe(bsdf_from(params(0.5, 0.0)), [0.3, 0.1, 0.9])
    np.testing.assert_allclose(np_(front.eval_pdf(unit(-0.2, 0.3, 0.8))[0]), np_(value), rtol=1e-5)


def test_direction_test_uses_both_normals():
    """Shading normal tilted towards +x: a light just above the plane on the -x side passes
    dot(l, ng) > 0 but fails dot(l, ns) > 0, and one below the plane on the +x side fails ng."""
    ns = [math.sin(0.5), 0.0, math.cos(0.5)]
    probe = Probe(bsdf_from(params(0.8, 0.0)), [0.0, 0.0, 1.0], shading_normal=ns)
    above_but_behind_ns = unit(-0.9, 0.0, 0.1)
    below_but_in_front_of_ns = unit(0.99, 0.0, -0.05)
    fine = unit(0.3, 0.0, 0.9)
    for d in (above_but_behind_ns, below_but_in_front_of_ns):
        value, pdf = probe.eval_pdf(d)
        assert np.all(np_(value) == 0) and np.all(np_(pdf) == 0)
    value, pdf = probe.eval_pdf(fine)
    assert np.all(np_(value) > 0) and np.all(np_(pdf) > 0)


def test_shading_normal_below_ng_is_reflected():
    """ensure_normal_consistency step 1: ns with dot(ns, ng) < 0 is mirrored about the plane."""
    bad = Probe(bsdf_from(params(0.6, 0.0)), direction(30, 0), shading_normal=[0.3, 0.0, -0.95])
    good = Probe(bsdf_from(params(0.6, 0.0)), direction(30, 0), shading_normal=[0.3, 0.0, 0.95])
    d = mi.Vector3f(*direction(45, 100))
    np.testing.assert_allclose(np_(bad.eval_pdf(d)[0]), np_(good.eval_pdf(d)[0]), rtol=1e-6)


# ------------------------------------------------------------------ alpha


@pytest.mark.parametrize(
    "mode,alpha,opacity",
    [
        (gltf_bsdf.ALPHA_BLEND, 0.3, 0.3),
        (gltf_bsdf.ALPHA_MASK, 0.3, 0.0),
        (gltf_bsdf.ALPHA_MASK, 0.7, 1.0),
        (gltf_bsdf.ALPHA_OPAQUE, 0.3, 1.0),
    ],
)
def test_alpha_is_a_null_lobe(mode, alpha, opacity):
    probe = Probe(
        bsdf_from(params(0.5, 0.0, alpha=alpha, alpha_mode=mode, alpha_cutoff=0.5)),
        direction(30, 0),
    )
    assert np.allclose(np_(probe.null_transmission()), 1.0 - opacity)
    s1, s2 = uniform_samples(N, seed=5)
    bs, weight, _ = probe.sample(s1, s2)
    null = (np_(bs.sampled_type).astype(np.int64) & int(mi.BSDFFlags.Null)) != 0
    assert abs(null.mean() - (1.0 - opacity)) < 5 * math.sqrt(0.25 / N)
    if 0.0 < opacity < 1.0:  # the same check against a wrong opacity must fail
        assert not abs(null.mean() - (1.0 - opacity - 0.01)) < 5 * math.sqrt(0.25 / N)
    if null.any():
        assert np.allclose(np_(weight)[:, null], 1.0)
        assert np.allclose(np_(bs.pdf)[null], 1.0 - opacity)
    opaque = Probe(bsdf_from(params(0.5, 0.0)), direction(30, 0))
    d = mi.Vector3f(*direction(50, 70))
    np.testing.assert_allclose(
        np_(probe.eval_pdf(d)[0]), np_(opaque.eval_pdf(d)[0]) * opacity, rtol=1e-6, atol=1e-9
    )


# ------------------------------------------------------------------ textures


def test_mask_thresholds_after_bilinear_filtering():
    """The probe hits uv (0.5, 0.5): between a transparent and an opaque texel column the
    filtered alpha is exactly 0.5, so cutoff 0.49 is opaque and 0.51 transparent (thresholding
    texels first would give a stochastic 0.5 either way)."""
    alpha = np.array([[[0], [255]], [[0], [255]]], dtype=np.uint8)
    for cutoff, expected in ((0.49, 1.0), (0.51, 0.0)):
        b = bsdf_from(
            params(
                alpha_mode=gltf_bsdf.ALPHA_MASK,
                alpha_cutoff=cutoff,
                alpha_texture=_bitmap_texture(alpha, raw=True, wrap="clamp"),
            )
        )
        assert np.allclose(np_(Probe(b, direction(20, 0)).null_transmission()), 1.0 - expected)


def test_texture_channels_and_colour_spaces():
    """Base colour is sRGB-decoded; metallic = B and roughness = G of the raw MR texture."""
    base = np.full((2, 2, 3), 128, dtype=np.uint8)
    mr = np.zeros((2, 2, 3), dtype=np.uint8)
    mr[..., 1], mr[..., 2] = 153, 0  # roughness 0.6, metallic 0
    textured = bsdf_from(
        {
            "base_color_texture": _bitmap_texture(base, raw=False, wrap="clamp"),
            "metallic_roughness_texture": _bitmap_texture(mr, raw=True, wrap="clamp"),
            "metallic": 1.0,
            "roughness": 1.0,
        }
    )
    c = ((128 / 255 + 0.055) / 1.055) ** 2.4
    plain = bsdf_from(
        {"base_color_r": c, "base_color_g": c, "base_color_b": c, "metallic": 0.0, "roughness": 0.6}
    )
    d = mi.Vector3f(*direction(40, 150))
    a = np_(Probe(textured, direction(25, 0)).eval_pdf(d)[0])
    b = np_(Probe(plain, direction(25, 0)).eval_pdf(d)[0])
    np.testing.assert_allclose(a, b, rtol=1e-4)
