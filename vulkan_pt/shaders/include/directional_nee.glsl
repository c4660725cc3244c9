// Next-event estimation of directional lights: delta lights, so NEE only, MIS weight 1.
//
// The includer defines DIRECTIONAL_LIGHT(i) (a DirectionalLight of host_device.h).
#ifndef VPT_DIRECTIONAL_NEE_GLSL
#define VPT_DIRECTIONAL_NEE_GLSL

#include "brdf.glsl"
#include "shading_frame.glsl"
#include "shadow_ray.glsl"

// The radiance the first `light_count` directional lights send towards wo.
vec3 directional_nee(ShadingFrame fr, BrdfParams bp, vec3 wo, vec3 origin, uint light_count) {
  vec3 direct = vec3(0.0);
  for (uint i = 0u; i < light_count; ++i) {
    vec3 l = -DIRECTIONAL_LIGHT(i).direction.xyz;
    if (!direction_valid(fr, l)) continue;
    vec3 wi = frame_to_local(fr, l);
    vec3 f = brdf_eval(bp, wo, wi);
    if (max3(f) <= 0.0) continue;
    if (visible(origin, l)) direct += f * wi.z * DIRECTIONAL_LIGHT(i).irradiance.rgb;
  }
  return direct;
}

#endif
