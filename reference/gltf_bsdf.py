"""The glTF 2.0 metal-roughness BRDF as a Mitsuba 3 Python plugin ("gltf_pbr").

Written from docs/conventions.md in Mitsuba's own terms (Dr.Jit, world-space vectors), sharing
no code with the GLSL side. It owns everything the contract pins down at a surface hit:

- sidedness: one-sided (black from behind the geometric normal) unless double-sided, which
  flips ng and ns to the incoming side;
- the shading normal: interpolated vertex normal, optional tangent-space normal map, then the
  contract's ensure_normal_consistency rule;
- the direction test: a light direction l counts only if dot(l, ng) > 0 and dot(l, ns) > 0;
- the BRDF: Lambert (1 - F) c_diff / pi + F D Vis (GGX, height-correlated Smith), alpha =
  roughness^2 clamped to [1e-4, 1]; ``eval`` returns f * dot(l, ns) (Mitsuba's eval includes
  the cosine, and it must be the cosine with *our* ns, not Mitsuba's interpolated frame);
- alpha: MASK / BLEND as a null (pass-through) component, in the manner of Mitsuba's ``mask``
  BSDF, so ``volpath``'s shadow rays see stochastic alpha through ``eval_null_transmission``.

Sampling: a lobe choice by mean Fresnel vs. mean diffuse weight (deliberately not the Vulkan
side's luminance rule), GGX visible normals via ``mi.MicrofacetDistribution`` and a cosine
hemisphere around ns. ``pdf`` is the combined density of that sampler restricted to directions
that pass the direction test; sampled directions failing it are returned as invalid samples.

Mesh attributes the exporter adds (world space): ``vertex_shading_normal`` (3 floats, the
glTF vertex normals; every mesh has it) and, for normal-mapped materials, ``vertex_tangent`` (3)
and ``vertex_tangent_w`` (1, the bitangent sign); for materials with ``vertex_color``,
``vertex_color`` (3, COLOR_0's RGB) and ``vertex_color_alpha`` (1); for materials with a texture
on TEXCOORD_1, ``vertex_texcoord1`` (3: u, v, 0; Mitsuba interpolates 1 or 3 floats).

Texture coordinates: each texture slot reads Mitsuba's uv (TEXCOORD_0) or the TEXCOORD_1
attribute, then applies its KHR_texture_transform (a 2x3 affine map, ``SLOT_uv`` properties),
before the bitmap's own filtering and wrap mode.
"""

from __future__ import annotations

from reference.mitsuba_env import init_mitsuba, register_plugin

init_mitsuba()  # mi.BSDF exists only once a variant is set; the class binds to that variant

import drjit as dr  # noqa: E402
import mitsuba as mi  # noqa: E402

PLUGIN_NAME = "gltf_pbr"
ALPHA_OPAQUE, ALPHA_MASK, ALPHA_BLEND = 0, 1, 2
ALPHA_MIN = 1e-4
# The contract's bend of ns towards the viewer (ensure_normal_consistency step 2).
NS_VIEW_EPS = 1e-3
NORMAL_ATTR = "vertex_shading_normal"
TANGENT_ATTR = "vertex_tangent"
TANGENT_SIGN_ATTR = "vertex_tangent_w"
COLOR_ATTR = "vertex_color"
COLOR_ALPHA_ATTR = "vertex_color_alpha"
TEXCOORD1_ATTR = "vertex_texcoord1"
SLOTS = ("base_color", "metallic_roughness", "normal")  # the textures this plugin reads
IDENTITY_UV = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0)


def _dot(a: mi.Vector3f, b: mi.Vector3f) -> mi.Float:
    return dr.dot(a, b)


def _mean(c: mi.Color3f) -> mi.Float:
    return (c.x + c.y + c.z) * (1.0 / 3.0)


class GltfPbrBSDF(mi.BSDF):
    """glTF metal-roughness BRDF. Properties (all optional):

    base_color_r/g/b, alpha (factors), metallic, roughness, normal_scale, alpha_mode (0/1/2),
    alpha_cutoff, double_sided, and textures base_color_texture (sRGB RGB), alpha_texture
    (1 channel, linear), metallic_roughness_texture (raw: B metallic, G roughness),
    normal_texture (raw).
    """

    def __init__(self, props: mi.Properties) -> None:
        super().__init__(props)
        self.base_color = (
            float(props.get("base_color_r", 1.0)),
            float(props.get("base_color_g", 1.0)),
            float(props.get("base_color_b", 1.0)),
        )
        self.alpha_factor = float(props.get("alpha", 1.0))
        self.metallic = float(props.get("metallic", 1.0))
        self.roughness = float(props.get("roughness", 1.0))
        self.normal_scale = float(props.get("normal_scale", 1.0))
        self.alpha_mode = int(props.get("alpha_mode", ALPHA_OPAQUE))
        self.alpha_cutoff = float(props.get("alpha_cutoff", 0.5))
        self.double_sided = bool(props.get("double_sided", False))
        self.base_color_tex = props.get("base_color_texture", None)
        self.alpha_tex = props.get("alpha_texture", None)
        self.mr_tex = props.get("metallic_roughness_texture", None)
        self.normal_tex = props.get("normal_texture", None)
        self.vertex_color = bool(props.get("vertex_color", False))
        # per slot: (texcoord set, 2x3 transform); the alpha texture shares base colour's
        self.uv_maps = {
            slot: (int(props.get(f"{slot}_texcoord", 0)),
                   tuple(float(props.get(f"{slot}_uv_{k}", IDENTITY_UV[k])) for k in range(6)))
            for slot in SLOTS
        }
        if self.alpha_mode not in (ALPHA_OPAQUE, ALPHA_MASK, ALPHA_BLEND):
            raise ValueError(f"gltf_pbr: alpha_mode {self.alpha_mode} is not 0, 1 or 2")

        sides = mi.BSDFFlags.FrontSide
        if self.double_sided:
            sides = sides | mi.BSDFFlags.BackSide
        reflect = mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.GlossyReflection | sides
        components = [mi.BSDFFlags.DiffuseReflection | sides, mi.BSDFFlags.GlossyReflection | sides]
        flags = reflect
        self.has_null = self.alpha_mode != ALPHA_OPAQUE
        if self.has_null:
            null = mi.BSDFFlags.Null | mi.BSDFFlags.FrontSide | mi.BSDFFlags.BackSide
            components.append(null)
            flags = flags | null
        self.m_components = [int(c) for c in components]
        self.m_flags = int(flags)

    # ------------------------------------------------------------------ surface setup

    def _at(self, slot: str, si: mi.SurfaceInteraction3f, active: mi.Bool):
        """``si`` with the uv this slot's texture reads: its set, then its transform."""
        texcoord, t = self.uv_maps[slot]
        if texcoord == 0 and t == IDENTITY_UV:
            return si
        if texcoord == 1:
            a = si.shape.eval_attribute_3(TEXCOORD1_ATTR, si, active)
            u, v = a.x, a.y
        else:
            u, v = si.uv.x, si.uv.y
        out = mi.SurfaceInteraction3f(si)
        out.uv = mi.Point2f(t[0] * u + t[1] * v + t[2], t[3] * u + t[4] * v + t[5])
        return out

    def _material(self, si: mi.SurfaceInteraction3f, active: mi.Bool):
        """Base colour c, metallic m and GGX alpha a at the hit."""
        c = mi.Color3f(*self.base_color)
        if self.vertex_color:  # COLOR_0 multiplies the base colour
            c = c * mi.Color3f(si.shape.eval_attribute_3(COLOR_ATTR, si, active))
        if self.base_color_tex is not None:
            c = c * mi.Color3f(self.base_color_tex.eval(self._at("base_color", si, active), active))
        m = mi.Float(self.metallic)
        r = mi.Float(self.roughness)
        if self.mr_tex is not None:
            t = mi.Color3f(self.mr_tex.eval(self._at("metallic_roughness", si, active), active))
            m = m * t.z
            r = r * t.y
        a = dr.clip(r * r, ALPHA_MIN, 1.0)
        return c, dr.clip(m, 0.0, 1.0), a

    def _opacity(self, si: mi.SurfaceInteraction3f, active: mi.Bool) -> mi.Float:
        alpha = mi.Float(self.alpha_factor)
        if self.vertex_color:
            alpha = alpha * si.shape.eval_attribute_1(COLOR_ALPHA_ATTR, si, active)
        if self.alpha_tex is not None:
            alpha = alpha * self.alpha_tex.eval_1(self._at("base_color", si, active), active)
        if self.alpha_mode == ALPHA_MASK:
            return dr.select(alpha >= self.alpha_cutoff, 1.0, 0.0)
        if self.alpha_mode == ALPHA_BLEND:
            return dr.clip(alpha, 0.0, 1.0)
        return mi.Float(1.0)

    def _frame(self, si: mi.SurfaceInteraction3f, active: mi.Bool):
        """World-space (v, ng, ns, valid): the contract's sidedness and shading-normal rules."""
        v = si.to_world(si.wi)
        ng = dr.normalize(si.n)
        # The exporter gives Mitsuba flat triangles (so that its shading frame and its one-sided
        # area emitters follow ng) and the interpolated normals as an attribute.
        ns = dr.normalize(mi.Vector3f(si.shape.eval_attribute_3(NORMAL_ATTR, si, active)))
        if self.normal_tex is not None:
            ns = self._normal_mapped(si, ns, active)
        front = _dot(v, ng) > 0.0
        valid = active & (front | self.double_sided)
        if self.double_sided:
            ng = dr.select(front, ng, -ng)
            ns = dr.select(front, ns, -ns)
        # ensure_normal_consistency: reflect ns into ng's hemisphere, then bend it towards v.
        d = _dot(ns, ng)
        ns = dr.select(d < 0.0, ns - 2.0 * d * ng, ns)
        dv = _dot(v, ns)
        ns = dr.select(dv < NS_VIEW_EPS, dr.normalize(ns + (NS_VIEW_EPS - dv) * v), ns)
        return v, ng, ns, valid

    def _normal_mapped(self, si: mi.SurfaceInteraction3f, n: mi.Vector3f, active: mi.Bool):
        t = mi.Vector3f(si.shape.eval_attribute_3(TANGENT_ATTR, si, active))
        w = si.shape.eval_attribute_1(TANGENT_SIGN_ATTR, si, active)
        t = dr.normalize(t - n * _dot(n, t))  # Gram-Schmidt against the interpolated normal
        b = dr.select(w < 0.0, -1.0, 1.0) * dr.cross(n, t)
        tex = mi.Color3f(self.normal_tex.eval(self._at("normal", si, active), active))
        n_ts = mi.Vector3f(
            (2.0 * tex.x - 1.0) * self.normal_scale,
            (2.0 * tex.y - 1.0) * self.normal_scale,
            2.0 * tex.z - 1.0,
        )
        n_ts = dr.normalize(n_ts)
        return dr.normalize(t * n_ts.x + b * n_ts.y + n * n_ts.z)

    # ------------------------------------------------------------------ the formula

    @staticmethod
    def _brdf(v, wl, c, m, a) -> mi.Color3f:
        """f(v, l) of docs/conventions.md (no cosine) in ns's local frame (n = +z); callers
        ensure n.v > 0 and n.l > 0.

        D's denominator (n.h)^2 (a^2 - 1) + 1 is evaluated as sin^2 + a^2 cos^2 of the half
        vector: the same value, but the literal form cancels to 0 in float32 when a^2 < 6e-8
        (roughness < ~0.016), giving D = inf for a near-mirror.
        """
        nl = wl.z
        nv = v.z
        h = dr.normalize(v + wl)
        vh = dr.abs(_dot(v, h))
        c_diff = c * (1.0 - m)
        f0 = dr.lerp(mi.Color3f(0.04), c, m)
        F = f0 + (1.0 - f0) * dr.power(1.0 - vh, 5.0)
        a2 = a * a
        D = a2 / (dr.pi * dr.square(h.x * h.x + h.y * h.y + a2 * h.z * h.z))
        Vis = 0.5 / (
            nl * dr.sqrt(nv * nv * (1.0 - a2) + a2) + nv * dr.sqrt(nl * nl * (1.0 - a2) + a2)
        )
        return (1.0 - F) * c_diff * dr.inv_pi + F * (D * Vis)

    @staticmethod
    def _p_spec(nv, c, m) -> mi.Float:
        """Probability of the specular lobe: mean Schlick Fresnel at n.v vs. mean diffuse weight."""
        f0 = dr.lerp(mi.Color3f(0.04), c, m)
        ws = _mean(f0 + (1.0 - f0) * dr.power(1.0 - dr.clip(nv, 0.0, 1.0), 5.0))
        wd = _mean(c * (1.0 - m)) * (1.0 - ws)
        ratio = ws / dr.maximum(ws + wd, 1e-12)
        return dr.select(wd > 0.0, dr.clip(ratio, 0.1, 0.9), 1.0)

    @staticmethod
    def _lobe_pdfs(v_loc, l_loc, distr):
        """Solid-angle pdfs of the GGX-VNDF reflection and cosine lobes, in ns's local frame."""
        h = dr.normalize(v_loc + l_loc)
        lh = _dot(l_loc, h)
        pdf_spec = dr.select(lh > 0.0, distr.pdf(v_loc, h) / (4.0 * lh), 0.0)
        pdf_diff = dr.maximum(l_loc.z, 0.0) * dr.inv_pi
        return pdf_spec, pdf_diff

    def _eval_pdf_nested(self, si, wo, active):
        """(f * dot(l, ns), pdf) of the reflective part, before the opacity factor."""
        v, ng, ns, valid = self._frame(si, active)
        c, m, a = self._material(si, active)
        wl = si.to_world(wo)
        ok = valid & (_dot(wl, ng) > 0.0) & (_dot(wl, ns) > 0.0)
        frame = mi.Frame3f(ns)
        v_loc = frame.to_local(v)
        l_loc = frame.to_local(wl)
        distr = mi.MicrofacetDistribution(mi.MicrofacetType.GGX, a, True)
        pdf_spec, pdf_diff = self._lobe_pdfs(v_loc, l_loc, distr)
        p_spec = self._p_spec(v_loc.z, c, m)
        pdf = p_spec * pdf_spec + (1.0 - p_spec) * pdf_diff
        value = self._brdf(v_loc, l_loc, c, m, a) * l_loc.z
        return dr.select(ok, value, 0.0), dr.select(ok, pdf, 0.0)

    # ------------------------------------------------------------------ Mitsuba interface

    def sample(self, ctx, si, sample1, sample2, active=True):
        active = mi.Bool(active)
        opacity = self._opacity(si, active) if self.has_null else mi.Float(1.0)
        pick_null = active & (sample1 >= opacity)
        u1 = sample1 / dr.maximum(opacity, 1e-12)  # reuse sample1 for the lobe choice

        v, ng, ns, valid = self._frame(si, active)
        c, m, a = self._material(si, active)
        frame = mi.Frame3f(ns)
        v_loc = frame.to_local(v)
        distr = mi.MicrofacetDistribution(mi.MicrofacetType.GGX, a, True)
        p_spec = self._p_spec(v_loc.z, c, m)
        pick_spec = u1 < p_spec

        h, _ = distr.sample(v_loc, sample2)
        l_spec = 2.0 * _dot(v_loc, h) * h - v_loc
        l_diff = mi.warp.square_to_cosine_hemisphere(sample2)
        l_loc = dr.select(pick_spec, l_spec, l_diff)
        wl = frame.to_world(l_loc)

        pdf_spec, pdf_diff = self._lobe_pdfs(v_loc, l_loc, distr)
        pdf = p_spec * pdf_spec + (1.0 - p_spec) * pdf_diff
        ok = active & valid & ~pick_null & (_dot(wl, ng) > 0.0) & (_dot(wl, ns) > 0.0) & (pdf > 0.0)
        value = self._brdf(v_loc, l_loc, c, m, a) * l_loc.z

        bs = dr.zeros(mi.BSDFSample3f)
        bs.wo = si.to_local(wl)
        bs.eta = 1.0
        bs.pdf = dr.select(ok, pdf * opacity, 0.0)
        bs.sampled_component = dr.select(pick_spec, mi.UInt32(1), mi.UInt32(0))
        glossy = mi.UInt32(+mi.BSDFFlags.GlossyReflection)
        bs.sampled_type = dr.select(pick_spec, glossy, mi.UInt32(+mi.BSDFFlags.DiffuseReflection))
        # opacity cancels between eval (f cos * opacity) and pdf (pdf * opacity)
        weight = dr.select(ok, value / dr.maximum(pdf, 1e-20), 0.0)

        if self.has_null:
            bs.wo = dr.select(pick_null, -si.wi, bs.wo)
            bs.pdf = dr.select(pick_null, 1.0 - opacity, bs.pdf)
            bs.sampled_component = dr.select(pick_null, mi.UInt32(2), bs.sampled_component)
            bs.sampled_type = dr.select(pick_null, mi.UInt32(+mi.BSDFFlags.Null), bs.sampled_type)
            weight = dr.select(pick_null, 1.0, weight)
        return bs, mi.Color3f(weight)

    def eval(self, ctx, si, wo, active=True):
        active = mi.Bool(active)
        value, _ = self._eval_pdf_nested(si, wo, active)
        if self.has_null:
            value = value * self._opacity(si, active)
        return value

    def pdf(self, ctx, si, wo, active=True):
        active = mi.Bool(active)
        _, pdf = self._eval_pdf_nested(si, wo, active)
        if self.has_null:
            pdf = pdf * self._opacity(si, active)
        return pdf

    def eval_pdf(self, ctx, si, wo, active=True):
        active = mi.Bool(active)
        value, pdf = self._eval_pdf_nested(si, wo, active)
        if self.has_null:
            opacity = self._opacity(si, active)
            value = value * opacity
            pdf = pdf * opacity
        return value, pdf

    def eval_null_transmission(self, si, active=True):
        if not self.has_null:
            return mi.Color3f(0.0)
        return mi.Color3f(1.0 - self._opacity(si, mi.Bool(active)))

    def eval_diffuse_reflectance(self, si, active=True):
        c, m, _ = self._material(si, mi.Bool(active))
        return c * (1.0 - m)

    def traverse(self, callback) -> None:  # nothing differentiable is exposed
        return

    def parameters_changed(self, keys) -> None:
        return

    def to_string(self) -> str:
        return (
            f"GltfPbrBSDF[metallic={self.metallic}, roughness={self.roughness}, "
            f"alpha_mode={self.alpha_mode}, double_sided={self.double_sided}]"
        )


def register() -> None:
    """Register "gltf_pbr" for the current variant (plugins are per variant; call after init)."""
    register_plugin("bsdf", PLUGIN_NAME, GltfPbrBSDF)
