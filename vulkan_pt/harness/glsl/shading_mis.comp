#version 460
#extension GL_GOOGLE_include_directive : require
// The closest-hit's env NEE and BRDF continuation and the miss shader's MIS: the very include
// functions the stages call (env_nee, brdf_continuation, env_miss_radiance, direction_valid on
// the same shading_frame), run next to fresh evaluations of the same light and BRDF pdfs. The
// shims below stand in for what the stages supply: random numbers (sample_dims.glsl) and a
// shadow ray that always reaches the sky (shadow_ray.glsl).
layout(set = 0, binding = 0, std430) readonly buffer AliasQ { float env_q[]; };
layout(set = 0, binding = 1, std430) readonly buffer AliasIdx { uint env_alias[]; };
layout(set = 0, binding = 2, std430) readonly buffer AliasPmf { float env_pmf[]; };
layout(set = 0, binding = 3, std430) readonly buffer Radiance { float env_rgb[]; };

#define ENV_RADIANCE(i) vec3(env_rgb[3u * (i)], env_rgb[3u * (i) + 1u], env_rgb[3u * (i) + 2u])
#define ENV_ALIAS_Q(i) env_q[(i)]
#define ENV_ALIAS_IDX(i) env_alias[(i)]
#define ENV_PMF(i) env_pmf[(i)]
#include "include/env.glsl"
#include "include/brdf.glsl"
#include "include/mis.glsl"
#include "include/sample_dims.glsl"
#include "include/shading_frame.glsl"
#include "include/env_nee.glsl"
#include "include/continuation.glsl"
#include "include/env_miss.glsl"
#include "kernel_common.glsl"

struct ShadeIn {
  vec4 base_metallic;  // glTF base colour, metallic
  vec4 ns_roughness;   // world shading normal, glTF roughness
  vec4 ng;             // world geometric normal
  vec4 v;              // world direction towards the viewer
  vec4 u_brdf;         // dims DIM_LOBE, DIM_BRDF_U0, DIM_BRDF_U1, DIM_RR
  vec4 u_env;          // dims DIM_ENV_COIN, DIM_ENV_U, DIM_ENV_V, -
  uvec4 r_env;         // dim DIM_ENV_INDEX (all 32 bits), -
};

struct ShadeOut {
  vec4 nee;          // env_nee: (direct, shadow rays traced)
  vec4 light;        // the env sample: (dir, pdf)
  vec4 nee_fresh;    // at the env sample: (f, env_pdf)
  vec4 nee_fresh2;   // at the env sample: (env radiance, brdf_pdf)
  vec4 nee_miss;     // env_miss_radiance at the env sample, ray pdf = brdf_pdf: (radiance, wi.z)
  vec4 cont;         // brdf_continuation: (payload weight, payload pdf)
  vec4 cont_dir;     // (payload direction, terminate)
  vec4 cont_fresh;   // at the sampled direction: (f, brdf_pdf)
  vec4 cont_miss;    // env_miss_radiance along the continuation: (radiance, env_pdf)
  vec4 cont_fresh2;  // along the continuation: (env radiance, wi.z)
  vec4 cont_ref;     // brdf_sample with the same numbers, to world: (direction, valid)
  vec4 weights;      // fresh power heuristics: (w_nee, w_bsdf at the env sample, w_bsdf along
                     // the continuation, direction_valid at the env sample)
};

layout(set = 0, binding = 4, std430) readonly buffer Inputs { ShadeIn inputs[]; };
layout(set = 0, binding = 5, std430) writeonly buffer Outputs { ShadeOut outputs[]; };
layout(push_constant) uniform Push {
  uint n;
  uint width;
  uint height;
  uint pad;
  float cos_rot;
  float sin_rot;
  float scale;
} pc;

// ---- shims -------------------------------------------------------------------------------------
const uint DEPTH = 0u;  // the vertex the kernel shades
float g_u[DIMS_PER_VERTEX];
uint g_r[DIMS_PER_VERTEX];
uint g_shadow_rays;

float rand_dim(uint dim) { return g_u[(dim - vertex_dim(DEPTH, 0u)) % DIMS_PER_VERTEX]; }
uint rand_dim_u32(uint dim) { return g_r[(dim - vertex_dim(DEPTH, 0u)) % DIMS_PER_VERTEX]; }

bool visible(vec3 o, vec3 d) {  // an unoccluded sky
  g_shadow_rays += 1u;
  return true;
}

EnvInfo env_info() {
  EnvInfo e;
  e.width = pc.width;
  e.height = pc.height;
  e.cos_rot = pc.cos_rot;
  e.sin_rot = pc.sin_rot;
  e.scale = pc.scale;
  return e;
}

void main() {
  uint i = thread_index();
  if (i >= pc.n) return;
  ShadeIn x = inputs[i];
  for (uint k = 0u; k < DIMS_PER_VERTEX; ++k) {
    g_u[k] = 0.0;
    g_r[k] = 0u;
  }
  g_u[DIM_LOBE] = x.u_brdf.x;
  g_u[DIM_BRDF_U0] = x.u_brdf.y;
  g_u[DIM_BRDF_U1] = x.u_brdf.z;
  g_u[DIM_RR] = x.u_brdf.w;
  g_u[DIM_ENV_COIN] = x.u_env.x;
  g_u[DIM_ENV_U] = x.u_env.y;
  g_u[DIM_ENV_V] = x.u_env.z;
  g_r[DIM_ENV_INDEX] = x.r_env.x;

  // The closest-hit's shading-frame setup.
  ShadingFrame fr = shading_frame(normalize(x.ng.xyz), normalize(x.ns_roughness.xyz));
  vec3 wo = frame_to_local(fr, normalize(x.v.xyz));
  BrdfParams bp = brdf_params(x.base_metallic.rgb, x.base_metallic.a, x.ns_roughness.w);
  vec3 origin = vec3(0.0);
  EnvInfo e = env_info();
  ShadeOut o;

  // Env NEE as the closest-hit calls it, and fresh pdfs of the same light sample.
  g_shadow_rays = 0u;
  vec3 direct = env_nee(e, fr, bp, wo, origin, DEPTH, true);
  o.nee = vec4(direct, float(g_shadow_rays));
  EnvSample es = env_sample(e, g_r[DIM_ENV_INDEX], g_u[DIM_ENV_COIN], g_u[DIM_ENV_U],
                            g_u[DIM_ENV_V]);
  vec3 wi = frame_to_local(fr, es.dir);
  float light_pdf = env_pdf(e, es.dir);
  float bsdf_pdf = brdf_pdf(bp, wo, wi);
  o.light = vec4(es.dir, es.pdf);
  o.nee_fresh = vec4(brdf_eval(bp, wo, wi), light_pdf);
  o.nee_fresh2 = vec4(env_eval(e, es.dir), bsdf_pdf);
  float w_nee = power_heuristic(light_pdf, bsdf_pdf);
  float w_bsdf_at_light = power_heuristic(bsdf_pdf, light_pdf);
  bool valid_light = direction_valid(fr, es.dir);

  // The miss shader's radiance, as met by a BRDF-sampled ray along the light sample.
  o.nee_miss = vec4(env_miss_radiance(e, es.dir, bsdf_pdf, true, true), wi.z);  // env NEE on

  // The BRDF continuation as the closest-hit calls it, then the miss radiance along it with
  // the pdf the closest-hit hands on in the payload.
  Continuation c = brdf_continuation(fr, bp, wo, DEPTH);
  o.cont = c.valid ? vec4(c.weight, c.pdf) : vec4(0.0, 0.0, 0.0, -1.0);
  o.cont_dir = c.valid ? vec4(c.direction, 0.0) : vec4(0.0, 0.0, 0.0, 1.0);
  // The sampled local direction, recomputed with the same random numbers: pdfs of sharp lobes
  // are too ill-conditioned for a round trip through the world frame.
  BrdfSample ref = brdf_sample(bp, wo, g_u[DIM_LOBE], vec2(g_u[DIM_BRDF_U0], g_u[DIM_BRDF_U1]));
  vec3 wc = ref.wi;
  float cont_pdf = brdf_pdf(bp, wo, wc);
  o.cont_fresh = vec4(brdf_eval(bp, wo, wc), cont_pdf);
  o.cont_ref = vec4(frame_to_world(fr, wc), float(ref.valid));
  vec3 cont_dir = o.cont_dir.xyz;
  float cont_light_pdf = env_pdf(e, cont_dir);
  vec3 cont_miss = c.valid ? env_miss_radiance(e, c.direction, c.pdf, true, true) : vec3(0.0);
  o.cont_miss = vec4(cont_miss, cont_light_pdf);
  o.cont_fresh2 = vec4(env_eval(e, cont_dir), wc.z);
  float w_cont = power_heuristic(cont_pdf, cont_light_pdf);
  o.weights = vec4(w_nee, w_bsdf_at_light, w_cont, float(valid_light));
  outputs[i] = o;
}
