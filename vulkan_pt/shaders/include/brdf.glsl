// glTF 2.0 metal-roughness BRDF (compact form of the spec's Appendix B): Lambert diffuse weighted
// by (1 - F) plus GGX specular with the height-correlated Smith visibility term. Everything works
// in the local shading frame (normal = +Z). Each lobe keeps sample / eval / pdf side by side.
#ifndef VPT_BRDF_GLSL
#define VPT_BRDF_GLSL

#include "common.glsl"

const float MIN_ALPHA = 1e-4;
const float P_SPEC_MIN = 0.01;
const float P_SPEC_MAX = 0.99;

struct BrdfParams {
  vec3 c_diff;  // base colour * (1 - metallic)
  vec3 f0;      // mix(0.04, base colour, metallic)
  float alpha;  // roughness^2, clamped to [MIN_ALPHA, 1]
};

BrdfParams brdf_params(vec3 base_color, float metallic, float roughness) {
  BrdfParams p;
  p.c_diff = base_color * (1.0 - metallic);
  p.f0 = mix(vec3(0.04), base_color, metallic);
  p.alpha = clamp(roughness * roughness, MIN_ALPHA, 1.0);
  return p;
}

vec3 fresnel_schlick(vec3 f0, float cos_theta) {
  float m = clamp(1.0 - cos_theta, 0.0, 1.0);
  float m5 = (m * m) * (m * m) * m;
  return f0 + (1.0 - f0) * m5;
}

// ---- GGX microfacet distribution -------------------------------------------------------------
// D written with sin^2 = h.x^2 + h.y^2 so that near-mirror lobes keep their precision.
float ggx_d(float alpha, vec3 h) {
  float a2 = alpha * alpha;
  float d = h.z * h.z * a2 + (h.x * h.x + h.y * h.y);
  return a2 / (PI * d * d);
}

float ggx_g1(float alpha, float cos_v) {
  float a2 = alpha * alpha;
  return 2.0 * cos_v / (cos_v + sqrt(a2 + (1.0 - a2) * cos_v * cos_v));
}

// Height-correlated Smith term divided by 4 n.l n.v (glTF's V_GGX).
float ggx_vis_height_correlated(float alpha, float nl, float nv) {
  float a2 = alpha * alpha;
  float gv = nl * sqrt(nv * nv * (1.0 - a2) + a2);
  float gl = nv * sqrt(nl * nl * (1.0 - a2) + a2);
  return 0.5 / (gv + gl);
}

// ---- specular lobe: GGX visible-normal sampling (Heitz 2018) ---------------------------------
// F D Vis, with the Fresnel term F at the half vector h that brdf_eval shares with the diffuse lobe.
vec3 specular_eval(float alpha, vec3 F, vec3 h, vec3 wo, vec3 wi) {
  return F * ggx_d(alpha, h) * ggx_vis_height_correlated(alpha, wi.z, wo.z);
}

vec3 specular_sample_h(float alpha, vec3 wo, vec2 u) {
  vec3 vh = normalize(vec3(alpha * wo.x, alpha * wo.y, wo.z));
  float lensq = vh.x * vh.x + vh.y * vh.y;
  vec3 t1 = lensq > 0.0 ? vec3(-vh.y, vh.x, 0.0) * inversesqrt(lensq) : vec3(1.0, 0.0, 0.0);
  vec3 t2 = cross(vh, t1);
  float r = sqrt(u.x);
  float phi = TWO_PI * u.y;
  float p1 = r * cos(phi);
  float p2 = r * sin(phi);
  float s = 0.5 * (1.0 + vh.z);
  p2 = (1.0 - s) * sqrt(max(0.0, 1.0 - p1 * p1)) + s * p2;
  vec3 nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
  return normalize(vec3(alpha * nh.x, alpha * nh.y, max(0.0, nh.z)));
}

// pdf of wi = reflect(-wo, h): D_v(h) / (4 wo.h) with D_v = G1(wo) max(0, wo.h) D(h) / wo.z.
float specular_pdf(float alpha, vec3 wo, vec3 wi) {
  if (wo.z <= 0.0 || wi.z <= 0.0) return 0.0;
  vec3 h = normalize(wo + wi);
  float oh = dot(wo, h);
  if (oh <= 0.0) return 0.0;
  return ggx_g1(alpha, wo.z) * ggx_d(alpha, h) / (4.0 * wo.z);
}

// wi = reflect(-wo, h) for a visible normal h.
vec3 specular_sample(float alpha, vec3 wo, vec2 u) {
  vec3 h = specular_sample_h(alpha, wo, u);
  return 2.0 * dot(wo, h) * h - wo;
}

// ---- diffuse lobe: cosine-weighted hemisphere ------------------------------------------------
// Lambert weighted by the light the specular lobe does not reflect, (1 - F).
vec3 diffuse_eval(vec3 c_diff, vec3 F) { return (1.0 - F) * c_diff * INV_PI; }

vec3 diffuse_sample(vec2 u) {
  float r = sqrt(u.x);
  float phi = TWO_PI * u.y;
  return vec3(r * cos(phi), r * sin(phi), sqrt(max(0.0, 1.0 - u.x)));
}

float diffuse_pdf(vec3 wi) { return wi.z > 0.0 ? wi.z * INV_PI : 0.0; }

// ---- the full BRDF -----------------------------------------------------------------------------
vec3 brdf_eval(BrdfParams p, vec3 wo, vec3 wi) {
  if (wo.z <= 0.0 || wi.z <= 0.0) return vec3(0.0);
  vec3 h = normalize(wo + wi);
  vec3 F = fresnel_schlick(p.f0, abs(dot(wo, h)));
  return diffuse_eval(p.c_diff, F) + specular_eval(p.alpha, F, h, wo, wi);
}

// Probability of choosing the specular lobe, from the Fresnel luminance at the view angle.
float specular_probability(BrdfParams p, vec3 wo) {
  float fs = luminance(fresnel_schlick(p.f0, wo.z));
  float fd = luminance(p.c_diff) * (1.0 - fs);
  // Without a diffuse term (metals, black dielectrics) the diffuse lobe carries nothing:
  // sampling it with the clamp's 1 % only adds zero-valued samples (a near-mirror white metal
  // then returns 1 / 0.99 or 0, a two-point estimator; found by vpt stress). Mitsuba's plugin
  // makes the same choice. (Tested on the colour, not on fd: fd also vanishes where Fs rounds
  // to 1 at n.v < 1e-8, while the diffuse term, (1 - F(v.h)), need not.)
  if (!(max3(p.c_diff) > 0.0)) return 1.0;
  return clamp(fs / (fs + fd), P_SPEC_MIN, P_SPEC_MAX);
}

// The combined pdf of both lobes: what the estimator divides by, whichever lobe sampled wi.
float brdf_pdf(BrdfParams p, vec3 wo, vec3 wi) {
  float ps = specular_probability(p, wo);
  return ps * specular_pdf(p.alpha, wo, wi) + (1.0 - ps) * diffuse_pdf(wi);
}

struct BrdfSample {
  vec3 wi;
  float pdf;      // combined pdf
  vec3 weight;    // f * cos / pdf
  bool valid;
  bool specular;  // which lobe produced wi (for tests and statistics only)
};

BrdfSample brdf_sample(BrdfParams p, vec3 wo, float u_lobe, vec2 u) {
  BrdfSample s;
  s.valid = false;
  s.pdf = 0.0;
  s.weight = vec3(0.0);
  float ps = specular_probability(p, wo);
  s.specular = u_lobe < ps;
  s.wi = s.specular ? specular_sample(p.alpha, wo, u) : diffuse_sample(u);
  if (wo.z <= 0.0 || s.wi.z <= 0.0) return s;
  s.pdf = ps * specular_pdf(p.alpha, wo, s.wi) + (1.0 - ps) * diffuse_pdf(s.wi);
  if (!(s.pdf > 0.0)) return s;
  s.weight = brdf_eval(p, wo, s.wi) * s.wi.z / s.pdf;
  s.valid = true;
  return s;
}

#endif
