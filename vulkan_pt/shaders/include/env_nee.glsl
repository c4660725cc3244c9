// Next-event estimation of the environment: one alias-table light sample, weighted by the power
// heuristic against BRDF sampling of the same direction (the miss shader's partner,
// env_miss.glsl). The random numbers are vertex `depth`'s DIM_ENV_* dimensions.
#ifndef VPT_ENV_NEE_GLSL
#define VPT_ENV_NEE_GLSL

#include "brdf.glsl"
#include "env.glsl"
#include "mis.glsl"
#include "sample_dims.glsl"
#include "shading_frame.glsl"
#include "shadow_ray.glsl"

// The MIS-weighted radiance the environment sends towards wo through one light sample, zero
// when the sample is invalid or occluded (a shadow ray is traced only where it would count).
// mis = false: light sampling is the only strategy for the env (weight 1, PASS_FLAG_NEE_ONLY).
vec3 env_nee(EnvInfo e, ShadingFrame fr, BrdfParams bp, vec3 wo, vec3 origin, uint depth,
             bool mis) {
  EnvSample es = env_sample(e, rand_dim_u32(vertex_dim(depth, DIM_ENV_INDEX)),
                            rand_dim(vertex_dim(depth, DIM_ENV_COIN)),
                            rand_dim(vertex_dim(depth, DIM_ENV_U)),
                            rand_dim(vertex_dim(depth, DIM_ENV_V)));
  if (!(es.pdf > 0.0 && direction_valid(fr, es.dir))) return vec3(0.0);
  vec3 wi = frame_to_local(fr, es.dir);
  vec3 f = brdf_eval(bp, wo, wi);
  if (!(max3(f) > 0.0 && visible(origin, es.dir))) return vec3(0.0);
  float w = power_heuristic(es.pdf, brdf_pdf(bp, wo, wi));
  if (!mis) w = 1.0;
  return f * wi.z * env_eval(e, es.dir) * (w / es.pdf);
}

#endif
