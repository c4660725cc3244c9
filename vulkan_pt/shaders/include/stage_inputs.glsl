// What the concept includes ask of their includer, as the ray-tracing stages provide it from
// bindings.glsl: this pixel's random numbers (sample_dims.glsl's rand_dim / rand_dim_u32) and
// the environment's size and transform. The test kernels define their own instead.
//
// The including stage declares its PathPayload `path` first (raygen, closest-hit, miss): a
// launch renders pc.samples_per_launch samples per pixel and path.launch_sample says which.
#ifndef VPT_STAGE_INPUTS_GLSL
#define VPT_STAGE_INPUTS_GLSL

#include "bindings.glsl"
#include "env.glsl"
#include "random.glsl"
#include "sample_dims.glsl"

// Sample s of a launch is the sample a one-sample launch s frames later would render: the same
// sample index and frame seed, so the image does not depend on the samples per launch.
uint path_sample_index() { return pc.sample_count + path.launch_sample; }
uint path_frame_seed() { return pc.frame_seed + path.launch_sample; }

float rand_dim(uint dim) {
  return rand_pt(dim, path_sample_index(), gl_LaunchIDEXT.xy, path_frame_seed(), pc.seed_key,
                 USE_PCG);
}
uint rand_dim_u32(uint dim) {
  return rand_u32(dim, path_sample_index(), gl_LaunchIDEXT.xy, path_frame_seed(), pc.seed_key,
                  USE_PCG);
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
