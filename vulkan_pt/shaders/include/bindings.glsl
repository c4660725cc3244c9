// Descriptor sets, push constants, specialization constants and payloads of the reference-view
// pipeline. Set 0 global, set 1 bindless textures, set 2 render targets, set 3 push descriptor.
// The layouts of the structs are host_device.h's; the concept includes see this file only
// through the accessor macros at the end (a test kernel defines its own).
#ifndef VPT_BINDINGS_GLSL
#define VPT_BINDINGS_GLSL

#extension GL_EXT_ray_tracing : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_nonuniform_qualifier : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

// ---- specialization constants: leave out what the scene does not need ------------------------
layout(constant_id = 0) const bool HAS_ENV = false;       // environment map present
layout(constant_id = 1) const bool ENV_NEE = false;       // env importance sampling (+ MIS)
layout(constant_id = 2) const bool HAS_LIGHTS = false;    // directional lights in the light loop
layout(constant_id = 3) const bool HAS_TEXTURES = false;  // any texture fetch at all
layout(constant_id = 4) const bool HAS_ALPHA = false;     // MASK / BLEND geometry (any-hit)
layout(constant_id = 5) const bool USE_PCG = false;       // PCG sampler instead of Sobol
layout(constant_id = 6) const bool WRITE_AUX = true;      // aux albedo / normal images
layout(constant_id = 7) const bool HAS_NORMAL_TEXTURES = false;    // a material's normal map
layout(constant_id = 8) const bool HAS_EMISSIVE_TEXTURES = false;  // a material's emissive map

#include "host_device.h"

// ---- push constants ------------------------------------------------------------------------------
layout(push_constant) uniform PushBlock { PushConstants pc; };

// ---- set 0: global -------------------------------------------------------------------------------
layout(set = 0, binding = 0) uniform GlobalsBlock { Globals globals; };
layout(set = 0, binding = 1, std430) readonly buffer Lights { DirectionalLight lights[]; };
layout(set = 0, binding = 2, std430) readonly buffer Materials { Material materials[]; };
layout(set = 0, binding = 3, std430) readonly buffer Instances { InstanceInfo instances[]; };
layout(set = 0, binding = 4) uniform accelerationStructureEXT tlas;

// Vertex and index memory, addressed by GeometryInfo.
layout(buffer_reference, std430, buffer_reference_align = 4) readonly buffer FloatBuffer {
  float v[];
};
layout(buffer_reference, std430, buffer_reference_align = 4) readonly buffer UintBuffer {
  uint v[];
};
layout(set = 0, binding = 5, std430) readonly buffer Geometries { GeometryInfo geometries[]; };

layout(set = 0, binding = 6, std430) readonly buffer EnvAlias { EnvAliasEntry env_alias[]; };
layout(set = 0, binding = 7, std430) readonly buffer EnvRadiance { float env_rgb[]; };
layout(set = 0, binding = 8, std430) readonly buffer BlueNoise { uint blue_noise[]; };

// ---- set 1: bindless textures ---------------------------------------------------------------------
layout(set = 1, binding = 0) uniform sampler2D textures[];

// ---- set 2: render targets (the denoised image, uploaded by the host denoiser) ----------------
layout(set = 2, binding = 0, rgba32f) uniform image2D denoised_image;

// ---- set 3: push descriptor, updated per pass ---------------------------------------------------------
layout(set = 3, binding = 0, rgba32f) uniform image2D accumulation;  // a: invalid-sample count
layout(set = 3, binding = 1, rgba32f) uniform image2D albedo_aux;
layout(set = 3, binding = 2, rgba32f) uniform image2D normal_aux;
layout(set = 3, binding = 3, std430) readonly buffer Sobol { uint sobol_v[]; };
layout(set = 3, binding = 4, std430) buffer StatsBlock { Stats stats; };

// ---- payloads -------------------------------------------------------------------------------------
struct PathPayload {
  vec3 radiance;   // out: emission + NEE at this vertex, not yet times the path throughput
  float pdf;       // in: combined BRDF pdf of the ray being traced (< 0: no MIS, e.g. camera ray)
                   // out: combined BRDF pdf of the sampled continuation
  vec3 weight;     // out: f cos / pdf of the continuation
  uint terminate;  // out: 1 when the path ends here (miss, back face, last vertex, rejected)
  vec3 origin;     // out: continuation ray
  uint depth;      // in: vertex index (0 = camera ray's hit)
  vec3 direction;
  uint shadow_rays;  // out: shadow rays traced at this vertex
  vec3 albedo;     // out (depth 0): aux albedo
  uint launch_sample;  // in: which of the launch's pc.samples_per_launch samples this path is
  vec3 normal;     // out (depth 0): aux shading normal
  float pad1;
};

struct ShadowPayload {
  uint visible;
};

const float T_MIN = 0.0;  // offset_ray moves the origin off the surface instead
const float T_MAX = 1e30;

// Accessors the concept includes expect (random.glsl, env.glsl, surface.glsl,
// directional_nee.glsl): they read the pipeline's data only through these.
#define SOBOL_V(i) sobol_v[(i)]
#define BLUE_NOISE(i) blue_noise[(i)]
#define ENV_RADIANCE(i) vec3(env_rgb[3u * (i)], env_rgb[3u * (i) + 1u], env_rgb[3u * (i) + 2u])
#define ENV_ALIAS_Q(i) env_alias[(i)].q
#define ENV_ALIAS_IDX(i) env_alias[(i)].alias
#define ENV_PMF(i) env_alias[(i)].pmf
#define MATERIAL(i) materials[(i)]
#define INSTANCE_GEOMETRY(custom_index) geometries[instances[(custom_index)].geometry]
#define TEXTURE(i) textures[nonuniformEXT(i)]
#define DIRECTIONAL_LIGHT(i) lights[(i)]

#endif
