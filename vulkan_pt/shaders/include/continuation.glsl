// The path's continuation at a vertex: multi-lobe BRDF sampling with the combined pdf of both
// lobes, which is also the pdf the next vertex's miss MIS (env_miss.glsl) weighs it with. The
// random numbers are vertex `depth`'s DIM_LOBE and DIM_BRDF_U* dimensions.
#ifndef VPT_CONTINUATION_GLSL
#define VPT_CONTINUATION_GLSL

#include "brdf.glsl"
#include "sample_dims.glsl"
#include "shading_frame.glsl"

struct Continuation {
  vec3 direction;  // world space
  float pdf;       // combined BRDF pdf of direction
  vec3 weight;     // f cos / pdf
  bool valid;      // false: the path ends here (no sample, or one below either surface)
};

Continuation brdf_continuation(ShadingFrame fr, BrdfParams bp, vec3 wo, uint depth) {
  Continuation c;
  c.valid = false;
  BrdfSample bs = brdf_sample(bp, wo, rand_dim(vertex_dim(depth, DIM_LOBE)),
                              vec2(rand_dim(vertex_dim(depth, DIM_BRDF_U0)),
                                   rand_dim(vertex_dim(depth, DIM_BRDF_U1))));
  if (!bs.valid) return c;
  c.direction = frame_to_world(fr, bs.wi);
  if (!direction_valid(fr, c.direction)) return c;
  c.weight = bs.weight;
  c.pdf = bs.pdf;
  c.valid = true;
  return c;
}

#endif
