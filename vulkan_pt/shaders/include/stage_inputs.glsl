// What the concept includes ask of their includer, as the ray-tracing stages provide it from
// bindings.glsl: this pixel's random numbers (sample_dims.glsl's rand_dim / rand_dim_u32) and
// the environment's size and transform. The test kernels define their own instead.
#ifndef VPT_STAGE_INPUTS_GLSL
#define VPT_STAGE_INPUTS_GLSL

#include "bindings.glsl"
#include "env.glsl"
#include "random.glsl"
#include "sample_dims.glsl"

float rand_dim(uint dim) {
  return rand_pt(dim, pc.sample_count, gl_LaunchIDEXT.xy, pc.frame_seed, pc.seed_key, USE_PCG);
}
uint rand_dim_u32(uint dim) {
  return rand_u32(dim, pc.sample_count, gl_LaunchIDEXT.xy, pc.frame_seed, pc.seed_key, USE_PCG);
}

EnvInfo env_info() {
  EnvInfo e;
  e.width = globals.counts.x;
  e.height = globals.counts.y;
  e.cos_rot = globals.env_params.x;
  e.sin_rot = globals.env_params.y;
  e.scale = globals.env_params.z;
  return e;
}

#endif
