#version 460
#extension GL_GOOGLE_include_directive : require
// Closest-hit: all shading. Emission, next-event estimation (directional lights as deltas with
// MIS weight 1; the environment by its alias table with the power heuristic), then the
// continuation by multi-lobe BRDF sampling with the combined pdf of both lobes.
#include "include/bindings.glsl"

layout(location = 0) rayPayloadInEXT PathPayload path;  // stage_inputs.glsl reads it

#include "include/stage_inputs.glsl"
#include "include/surface.glsl"
#include "include/directional_nee.glsl"
#include "include/env_nee.glsl"
#include "include/continuation.glsl"

layout(location = 1) rayPayloadEXT ShadowPayload shadow;

hitAttributeEXT vec2 hit_bary;

bool visible(vec3 origin, vec3 dir) {
  shadow.visible = 0u;
  uint flags = gl_RayFlagsTerminateOnFirstHitEXT | gl_RayFlagsSkipClosestHitShaderEXT;
  if (!HAS_ALPHA) flags |= gl_RayFlagsOpaqueEXT;
  traceRayEXT(tlas, flags, 0xFF, 0, 1, 1, origin, T_MIN, dir, T_MAX, 1);
  path.shadow_rays += 1u;
  return shadow.visible != 0u;
}

void main() {
  Triangle t = fetch_triangle(gl_InstanceCustomIndexEXT, gl_PrimitiveID);
  vec3 bary = vec3(1.0 - hit_bary.x - hit_bary.y, hit_bary.x, hit_bary.y);
  vec3 ray_dir = gl_WorldRayDirectionEXT;
  Surface s = make_surface(t, bary, gl_ObjectToWorldEXT, gl_WorldToObjectEXT, ray_dir);
  uint depth = path.depth;

  path.terminate = 1u;
  path.radiance = vec3(0.0);
  path.weight = vec3(0.0);
  if (depth == 0u) {
    path.albedo = vec3(0.0);
    path.normal = s.ng;
  }
  // Single-sided materials are black from behind; the surface still occludes.
  if (!s.front && s.material.double_sided == 0u) return;

  ShadingFrame fr = shading_frame(s.ng, s.ns);
  vec3 wo = frame_to_local(fr, -ray_dir);
  BrdfParams bp = brdf_params(s.base_color, s.metallic, s.roughness);

  path.radiance = s.emission;  // met by BRDF sampling only: weight 1
  if (depth == 0u) {
    path.albedo = s.base_color;
    path.normal = s.ns;
  }
  if (depth >= pc.max_bounces) return;  // the last vertex only adds its emission

  vec3 origin = offset_ray(s.position, s.ng, s.p_error);
  vec3 direct = vec3(0.0);
  if (HAS_LIGHTS) direct = directional_nee(fr, bp, wo, origin, globals.counts.z);
  if (ENV_NEE) {
    bool mis = (pc.flags & PASS_FLAG_NEE_ONLY) == 0u;
    direct += env_nee(env_info(), fr, bp, wo, origin, depth, mis);
  }
  path.radiance += direct;

  Continuation c = brdf_continuation(fr, bp, wo, depth);
  if (!c.valid) return;
  path.weight = c.weight;
  path.pdf = c.pdf;
  path.origin = origin;
  path.direction = c.direction;
  path.terminate = 0u;
}
