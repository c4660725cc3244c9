#version 460
#extension GL_GOOGLE_include_directive : require
// Closest-hit: all shading. Emission, next-event estimation (directional lights as deltas with
// MIS weight 1; the environment by its alias table with the power heuristic), then the
// continuation by multi-lobe BRDF sampling with the combined pdf of both lobes.
#include "include/bindings.glsl"
#include "include/surface.glsl"
#include "include/brdf.glsl"
#include "include/mis.glsl"

layout(location = 0) rayPayloadInEXT PathPayload path;
layout(location = 1) rayPayloadEXT ShadowPayload shadow;

hitAttributeEXT vec2 hit_bary;

// Directions count only above both the geometric and the shading surface: no light leaks.
bool direction_valid(Surface s, vec3 l) { return dot(l, s.ng) > 0.0 && dot(l, s.ns) > 0.0; }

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

  vec3 v = -ray_dir;
  vec3 tangent, bitangent;
  make_basis(s.ns, tangent, bitangent);
  vec3 wo = to_local(v, tangent, bitangent, s.ns);
  BrdfParams bp = brdf_params(s.base_color, s.metallic, s.roughness);

  path.radiance = s.emission;  // met by BRDF sampling only: weight 1
  if (depth == 0u) {
    path.albedo = s.base_color;
    path.normal = s.ns;
  }
  if (depth >= pc.max_bounces) return;  // the last vertex only adds its emission

  vec3 origin = offset_ray(s.position, s.ng);
  vec3 direct = vec3(0.0);

  if (HAS_LIGHTS) {
    uint n_lights = globals.counts.z;
    for (uint i = 0u; i < n_lights; ++i) {
      vec3 l = -lights[i].direction.xyz;
      if (!direction_valid(s, l)) continue;
      vec3 wi = to_local(l, tangent, bitangent, s.ns);
      vec3 f = brdf_eval(bp, wo, wi);
      if (max3(f) <= 0.0) continue;
      if (visible(origin, l)) direct += f * wi.z * lights[i].irradiance.rgb;
    }
  }

  if (ENV_NEE) {
    EnvInfo e = env_info();
    EnvSample es = env_sample(e, rand_dim_u32(vertex_dim(depth, DIM_ENV_INDEX)),
                              rand_dim(vertex_dim(depth, DIM_ENV_COIN)),
                              rand_dim(vertex_dim(depth, DIM_ENV_U)),
                              rand_dim(vertex_dim(depth, DIM_ENV_V)));
    if (es.pdf > 0.0 && direction_valid(s, es.dir)) {
      vec3 wi = to_local(es.dir, tangent, bitangent, s.ns);
      vec3 f = brdf_eval(bp, wo, wi);
      if (max3(f) > 0.0 && visible(origin, es.dir)) {
        float w = power_heuristic(es.pdf, brdf_pdf(bp, wo, wi));
        direct += f * wi.z * env_eval(e, es.dir) * (w / es.pdf);
      }
    }
  }
  path.radiance += direct;

  BrdfSample bs = brdf_sample(bp, wo, rand_dim(vertex_dim(depth, DIM_LOBE)),
                              vec2(rand_dim(vertex_dim(depth, DIM_BRDF_U0)),
                                   rand_dim(vertex_dim(depth, DIM_BRDF_U1))));
  if (!bs.valid) return;
  vec3 l = to_world(bs.wi, tangent, bitangent, s.ns);
  if (!direction_valid(s, l)) return;
  path.weight = bs.weight;
  path.pdf = bs.pdf;
  path.origin = origin;
  path.direction = l;
  path.terminate = 0u;
}
