#version 460
#extension GL_GOOGLE_include_directive : require
// Bare-traversal closest-hit (benchmark only): no vertex fetch, no material, no texture, no NEE
// sampling. It continues the path in a cheap hashed direction on the hemisphere the ray came
// from and traces one shadow ray per vertex, as the path tracer's NEE does, so that the same
// raygen counts rays the same way: the rays/s it reaches is lavapipe's traversal limit for this
// scene's rays with the raygen's own loop, atomics and accumulation kept.
#include "include/bindings.glsl"
#include "include/random.glsl"

layout(location = 0) rayPayloadInEXT PathPayload path;
layout(location = 1) rayPayloadEXT ShadowPayload shadow;

vec3 hemisphere(vec3 n, uint h) {  // uniform on the hemisphere around n, from one hash
  float u = u32_to_unit_float(h);
  float v = u32_to_unit_float(pcg_hash(h));
  float z = u;
  float r = sqrt(max(0.0, 1.0 - z * z));
  float phi = 6.283185307 * v;
  vec3 t = normalize(abs(n.x) > 0.5 ? vec3(n.y, -n.x, 0.0) : vec3(0.0, n.z, -n.y));
  return normalize(r * cos(phi) * t + r * sin(phi) * cross(n, t) + z * n);
}

void main() {
  vec3 d = gl_WorldRayDirectionEXT;
  vec3 p = gl_WorldRayOriginEXT + gl_HitTEXT * d;
  vec3 back = -d;
  vec3 origin = p + back * (1e-4 * (1.0 + max(max(abs(p.x), abs(p.y)), abs(p.z))));
  // The frame of the launch's sample this path is (a launch may render several).
  uint h = hash_combine(hash_combine(pc.seed_key, pc.frame_seed + path.launch_sample),
                        hash_combine(gl_LaunchIDEXT.x * 65536u + gl_LaunchIDEXT.y, path.depth));
  path.radiance = vec3(0.0);
  path.weight = vec3(1.0);
  path.terminate = path.depth >= pc.max_bounces ? 1u : 0u;
  if (path.depth == 0u) {
    path.albedo = vec3(0.0);
    path.normal = back;
  }
  if (path.terminate != 0u) return;
  shadow.visible = 0u;
  uint flags = gl_RayFlagsTerminateOnFirstHitEXT | gl_RayFlagsSkipClosestHitShaderEXT;
  if (!HAS_ALPHA) flags |= gl_RayFlagsOpaqueEXT;
  traceRayEXT(tlas, flags, 0xFF, 0, 1, 1, origin, T_MIN, hemisphere(back, h), T_MAX, 1);
  path.shadow_rays += 1u;
  path.origin = origin;
  path.direction = hemisphere(back, pcg_hash(h ^ 0x68E31DA4u));
  path.pdf = -1.0;
}
