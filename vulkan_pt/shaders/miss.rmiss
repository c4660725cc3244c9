#version 460
#extension GL_GOOGLE_include_directive : require
// Environment miss: the lat-long map (Mitsuba envmap convention), MIS-weighted against env NEE
// when the ray was BRDF-sampled.
#include "include/bindings.glsl"

layout(location = 0) rayPayloadInEXT PathPayload path;  // stage_inputs.glsl reads it

#include "include/stage_inputs.glsl"
#include "include/env_miss.glsl"

void main() {
  path.terminate = 1u;
  path.albedo = vec3(0.0);
  path.normal = vec3(0.0);
  path.radiance = vec3(0.0);
  if (!HAS_ENV) return;
  EnvInfo e = env_info();
  vec3 dir = gl_WorldRayDirectionEXT;
  bool mis = (pc.flags & PASS_FLAG_NEE_ONLY) == 0u;
  path.radiance = env_miss_radiance(e, dir, path.pdf, ENV_NEE, mis);
  // OIDN's convention for directly visible background: the unweighted radiance.
  if (path.depth == 0u) path.albedo = env_eval(e, dir);
}
