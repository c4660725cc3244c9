#version 460
#extension GL_GOOGLE_include_directive : require
// Environment miss: the lat-long map (Mitsuba envmap convention), MIS-weighted against env NEE
// when the ray was BRDF-sampled.
#include "include/bindings.glsl"
#include "include/mis.glsl"

layout(location = 0) rayPayloadInEXT PathPayload path;

void main() {
  path.terminate = 1u;
  path.albedo = vec3(0.0);
  path.normal = vec3(0.0);
  path.radiance = vec3(0.0);
  if (!HAS_ENV) return;
  EnvInfo e = env_info();
  vec3 dir = gl_WorldRayDirectionEXT;
  vec3 Le = env_eval(e, dir);
  float w = 1.0;
  if (ENV_NEE && path.pdf > 0.0) w = power_heuristic(path.pdf, env_pdf(e, dir));
  path.radiance = Le * w;
  if (path.depth == 0u) path.albedo = Le;  // OIDN's convention for directly visible background
}
