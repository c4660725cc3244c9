// What a ray that leaves the scene brings back from the environment: the map's radiance,
// MIS-weighted against env NEE (env_nee.glsl) when the ray was BRDF-sampled.
#ifndef VPT_ENV_MISS_GLSL
#define VPT_ENV_MISS_GLSL

#include "env.glsl"
#include "mis.glsl"

// ray_pdf: the combined BRDF pdf the ray was sampled with (< 0: a camera ray, weight 1).
// nee: whether env NEE is on, i.e. whether the direction had a second strategy.
// mis = false with nee: light sampling is the env's only strategy, so BRDF-sampled rays bring 0.
vec3 env_miss_radiance(EnvInfo e, vec3 dir, float ray_pdf, bool nee, bool mis) {
  vec3 Le = env_eval(e, dir);
  float w = 1.0;
  if (nee && ray_pdf > 0.0) {
    w = power_heuristic(ray_pdf, env_pdf(e, dir));
    if (!mis) w = 0.0;
  }
  return Le * w;
}

#endif
