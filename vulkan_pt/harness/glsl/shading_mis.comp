#version 460
#extension GL_GOOGLE_include_directive : require
// The closest-hit's env NEE block, its BRDF continuation and the miss shader's MIS, transplanted
// verbatim from the stage files (the harness writes transplant/*.glsl from them), run next to
// fresh evaluations of the same light and BRDF pdfs. The shims below stand in for what the
// transplanted code reads from bindings.glsl / surface.glsl: constants, the payload, the
// surface, random numbers and a shadow ray that always reaches the sky.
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
#include "kernel_common.glsl"
#include "transplant/dims.glsl"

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
  vec4 nee;          // transplanted NEE: (direct, shadow rays traced)
  vec4 light;        // the env sample: (dir, pdf)
  vec4 nee_fresh;    // at the env sample: (f, env_pdf)
  vec4 nee_fresh2;   // at the env sample: (env radiance, brdf_pdf)
  vec4 nee_miss;     // transplanted miss at the env sample, payload pdf = brdf_pdf: (radiance, wi.z)
  vec4 cont;         // transplanted continuation: (payload weight, payload pdf)
  vec4 cont_dir;     // (payload direction, terminate)
  vec4 cont_fresh;   // at the sampled direction: (f, brdf_pdf)
  vec4 cont_miss;    // transplanted miss along the continuation: (radiance, env_pdf)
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
const bool HAS_ENV = true;
const bool ENV_NEE = true;

struct Surface {  // the fields of surface.glsl's Surface that the transplanted code reads
  vec3 ng;
  vec3 ns;
};

struct Payload {  // bindings.glsl's PathPayload, same field names
  vec3 radiance;
  float pdf;
  vec3 weight;
  uint terminate;
  vec3 origin;
  uint depth;
  vec3 direction;
  uint shadow_rays;
  vec3 albedo;
  vec3 normal;
};

Payload path;
Surface s;
BrdfParams bp;
vec3 wo;
vec3 tangent;
vec3 bitangent;
vec3 origin;
vec3 direct;
uint depth;
vec3 g_ray_dir;  // gl_WorldRayDirectionEXT of the transplanted miss shader
float g_u[DIMS_PER_VERTEX];
uint g_r[DIMS_PER_VERTEX];

EnvInfo env_info() {
  EnvInfo e;
  e.width = pc.width;
  e.height = pc.height;
  e.cos_rot = pc.cos_rot;
  e.sin_rot = pc.sin_rot;
  e.scale = pc.scale;
  return e;
}

float rand_dim(uint dim) { return g_u[(dim - vertex_dim(depth, 0u)) % DIMS_PER_VERTEX]; }
uint rand_dim_u32(uint dim) { return g_r[(dim - vertex_dim(depth, 0u)) % DIMS_PER_VERTEX]; }

bool visible(vec3 o, vec3 d) {  // an unoccluded sky
  path.shadow_rays += 1u;
  return true;
}

#include "transplant/closesthit.glsl"
#include "transplant/miss.glsl"

void reset_payload() {
  path.radiance = vec3(0.0);
  path.pdf = -1.0;
  path.weight = vec3(0.0);
  path.terminate = 1u;
  path.origin = vec3(0.0);
  path.depth = 0u;
  path.direction = vec3(0.0);
  path.shadow_rays = 0u;
  path.albedo = vec3(0.0);
  path.normal = vec3(0.0);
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
  s.ns = normalize(x.ns_roughness.xyz);
  s.ng = normalize(x.ng.xyz);
  make_basis(s.ns, tangent, bitangent);
  wo = to_local(normalize(x.v.xyz), tangent, bitangent, s.ns);
  bp = brdf_params(x.base_metallic.rgb, x.base_metallic.a, x.ns_roughness.w);
  origin = vec3(0.0);
  depth = 0u;
  EnvInfo e = env_info();
  ShadeOut o;

  // Env NEE, transplanted, and fresh pdfs of the same light sample.
  reset_payload();
  direct = vec3(0.0);
  transplant_env_nee();
  o.nee = vec4(direct, float(path.shadow_rays));
  EnvSample es = env_sample(e, g_r[DIM_ENV_INDEX], g_u[DIM_ENV_COIN], g_u[DIM_ENV_U],
                            g_u[DIM_ENV_V]);
  vec3 wi = to_local(es.dir, tangent, bitangent, s.ns);
  float light_pdf = env_pdf(e, es.dir);
  float bsdf_pdf = brdf_pdf(bp, wo, wi);
  o.light = vec4(es.dir, es.pdf);
  o.nee_fresh = vec4(brdf_eval(bp, wo, wi), light_pdf);
  o.nee_fresh2 = vec4(env_eval(e, es.dir), bsdf_pdf);
  float w_nee = power_heuristic(light_pdf, bsdf_pdf);
  float w_bsdf_at_light = power_heuristic(bsdf_pdf, light_pdf);
  bool valid_light = direction_valid(s, es.dir);

  // The miss shader, as met by a BRDF-sampled ray along the light sample's direction.
  reset_payload();
  path.depth = 1u;
  path.pdf = bsdf_pdf;
  g_ray_dir = es.dir;
  transplant_miss();
  o.nee_miss = vec4(path.radiance, wi.z);

  // The BRDF continuation, transplanted, then the miss shader along it with its payload pdf.
  reset_payload();
  transplant_continuation();
  o.cont = vec4(path.weight, path.pdf);
  o.cont_dir = vec4(path.direction, float(path.terminate));
  // The sampled local direction, recomputed with the same random numbers: pdfs of sharp lobes
  // are too ill-conditioned for a round trip through the world frame.
  BrdfSample ref = brdf_sample(bp, wo, g_u[DIM_LOBE], vec2(g_u[DIM_BRDF_U0], g_u[DIM_BRDF_U1]));
  vec3 wc = ref.wi;
  float cont_pdf = brdf_pdf(bp, wo, wc);
  o.cont_fresh = vec4(brdf_eval(bp, wo, wc), cont_pdf);
  o.cont_ref = vec4(to_world(wc, tangent, bitangent, s.ns), float(ref.valid));
  vec3 cont_dir = path.direction;
  bool cont_alive = path.terminate == 0u;
  float cont_light_pdf = env_pdf(e, cont_dir);
  if (cont_alive) {
    float payload_pdf = path.pdf;
    reset_payload();
    path.depth = 1u;
    path.pdf = payload_pdf;
    g_ray_dir = cont_dir;
    transplant_miss();
  } else {
    reset_payload();
  }
  o.cont_miss = vec4(path.radiance, cont_light_pdf);
  o.cont_fresh2 = vec4(env_eval(e, cont_dir), wc.z);
  float w_cont = power_heuristic(cont_pdf, cont_light_pdf);
  o.weights = vec4(w_nee, w_bsdf_at_light, w_cont, float(valid_light));
  outputs[i] = o;
}
