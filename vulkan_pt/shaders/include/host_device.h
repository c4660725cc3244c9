// Layouts shared by the GLSL stages and the C++ host: one definition of every struct that
// crosses the host/device boundary, and of the constants both sides rely on. GLSL includes it
// from bindings.glsl (after enabling GL_EXT_shader_explicit_arithmetic_types_int64); C++
// includes it with __cplusplus defined, where the aliases below give GLSL's type names.
//
// Padding is explicit: every vec3 sits at a 16-byte offset and is followed by a scalar or
// padding, every struct's size is a multiple of its std430 (std140 for Globals) alignment, so
// the C++ layout (checked by static_asserts in layouts.cpp) equals the GLSL one. Pad members are
// scalars (pad0, pad1, ...), never arrays: a std140 array has a stride of 16.
#ifndef VPT_HOST_DEVICE_H
#define VPT_HOST_DEVICE_H

#ifdef __cplusplus
#include <cstdint>
namespace vpt::device {
using uint = uint32_t;
struct vec3 {  // 12 bytes, 4-aligned: the explicit padding keeps GLSL's 16-byte alignment
  float x, y, z;
};
struct alignas(16) vec4 {
  float x, y, z, w;
};
struct alignas(16) uvec4 {
  uint x, y, z, w;
};
struct alignas(16) mat4 {  // column-major, as GLSL
  float m[16];
};
#define VPT_CONST constexpr
#else
#define VPT_CONST const
#endif

// Vertex layout: 18 floats (position 3, normal 3, uv0 2, tangent 4, uv1 2, colour 4), read
// through GeometryInfo. A mesh without COLOR_0 carries (1, 1, 1, 1): multiplying by it is exact.
VPT_CONST uint VERTEX_FLOATS = 18u;

// Material texture slots: bit (1 << slot) of Material.texcoord_sets selects TEXCOORD_1.
VPT_CONST uint TEX_SLOT_BASE_COLOR = 0u;
VPT_CONST uint TEX_SLOT_METALLIC_ROUGHNESS = 1u;
VPT_CONST uint TEX_SLOT_NORMAL = 2u;
VPT_CONST uint TEX_SLOT_EMISSIVE = 3u;

// Material.alpha_mode (glTF alphaMode).
VPT_CONST uint ALPHA_MODE_OPAQUE = 0u;
VPT_CONST uint ALPHA_MODE_MASK = 1u;
VPT_CONST uint ALPHA_MODE_BLEND = 2u;

// PushConstants.flags
VPT_CONST uint PASS_FLAG_PER_FRAME = 1u;  // store this frame's sample, do not average
// The environment by light sampling alone: NEE with weight 1, BRDF-sampled rays that reach the
// env bring nothing (camera rays still see it). Without the flag and with ENV_NEE off the env
// is reached by BRDF sampling alone; with ENV_NEE on and no flag, MIS combines the two.
VPT_CONST uint PASS_FLAG_NEE_ONLY = 2u;

struct PushConstants {
  uint sample_count;  // samples already in the accumulation (0: overwrite)
  uint frame_seed;    // advances every frame, never reset
  uint seed_key;      // hash of the render's --seed
  uint max_bounces;
  float max_clamp;    // firefly clamp on a sample's max channel; 0 disables
  uint flags;         // PASS_FLAG_*
  // Consecutive samples this launch renders per pixel (>= 1): sample s of it is sample
  // sample_count + s of frame frame_seed + s, as s one-sample launches would render it.
  uint samples_per_launch;
  uint pad1;
};

struct Globals {  // std140 (uniform buffer)
  mat4 camera_to_world;
  mat4 inv_proj;
  vec4 env_params;  // env cos(rotation), sin(rotation), scale; w: camera znear
  uvec4 counts;     // env width, env height, light count, texture count
};

struct DirectionalLight {
  vec4 direction;   // xyz: unit propagation direction
  vec4 irradiance;  // rgb
};

struct Material {
  vec4 base_color;
  vec3 emissive;
  float metallic;
  float roughness;
  float normal_scale;
  float alpha_cutoff;
  uint alpha_mode;  // ALPHA_MODE_*
  int base_color_tex;  // texture index, -1: none
  int metallic_roughness_tex;
  int normal_tex;
  int emissive_tex;
  uint double_sided;
  uint texcoord_sets;  // bit (1 << TEX_SLOT_*): that texture reads TEXCOORD_1
  uint pad1;
  uint pad2;
  // KHR_texture_transform per slot, rows of a 2x3 affine map: uv' = (dot(u.xyz, (uv, 1)),
  // dot(v.xyz, (uv, 1))); identity (1, 0, 0), (0, 1, 0) is exact.
  vec4 base_color_uv_u;
  vec4 base_color_uv_v;
  vec4 metallic_roughness_uv_u;
  vec4 metallic_roughness_uv_v;
  vec4 normal_uv_u;
  vec4 normal_uv_v;
  vec4 emissive_uv_u;
  vec4 emissive_uv_v;
};

struct InstanceInfo {  // indexed by the TLAS instance's custom index
  uint geometry;       // index into the geometries
  uint pad0;
  uint pad1;
  uint pad2;
};

struct GeometryInfo {
  uint64_t vertices;  // device address of VERTEX_FLOATS floats per vertex
  uint64_t indices;   // device address of 3 uints per triangle
  uint material;
  uint vertex_count;
  uint pad0;
  uint pad1;
};

struct EnvAliasEntry {  // one sampling cell of the environment's alias table
  float q;     // probability of keeping this cell
  uint alias;  // the cell taken otherwise
  float pmf;   // the cell's probability, for env_pdf
};

struct Stats {  // counters the shaders add to (atomics)
  uint rays;
  uint nan_samples;
  uint inf_samples;
  uint negative_samples;
  uint paths;
};

#ifdef __cplusplus
}  // namespace vpt::device
#endif
#undef VPT_CONST

#endif
