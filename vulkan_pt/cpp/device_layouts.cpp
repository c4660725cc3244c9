#include "device_layouts.h"

namespace vpt {

namespace d = device;

// The std430 (Globals: std140) offsets the shaders see. A change of host_device.h that breaks
// the C++/GLSL correspondence (a vec3 off a 16-byte boundary, a missing pad) stops the build.
static_assert(sizeof(d::PushConstants) == 32 && offsetof(d::PushConstants, max_clamp) == 16 &&
              offsetof(d::PushConstants, flags) == 20);
static_assert(sizeof(d::Globals) == 160 && offsetof(d::Globals, inv_proj) == 64 &&
              offsetof(d::Globals, env_params) == 128 && offsetof(d::Globals, counts) == 144);
static_assert(sizeof(d::DirectionalLight) == 32 && offsetof(d::DirectionalLight, irradiance) == 16);
static_assert(sizeof(d::Material) == 208 && offsetof(d::Material, emissive) == 16 &&
              offsetof(d::Material, metallic) == 28 && offsetof(d::Material, roughness) == 32 &&
              offsetof(d::Material, alpha_mode) == 44 &&
              offsetof(d::Material, base_color_tex) == 48 &&
              offsetof(d::Material, double_sided) == 64 &&
              offsetof(d::Material, base_color_uv_u) == 80 &&
              offsetof(d::Material, emissive_uv_v) == 192);
static_assert(sizeof(d::InstanceInfo) == 16);
static_assert(sizeof(d::GeometryInfo) == 32 && offsetof(d::GeometryInfo, indices) == 8 &&
              offsetof(d::GeometryInfo, material) == 16 &&
              offsetof(d::GeometryInfo, vertex_count) == 20);
static_assert(sizeof(d::EnvAliasEntry) == 12 && offsetof(d::EnvAliasEntry, alias) == 4 &&
              offsetof(d::EnvAliasEntry, pmf) == 8);
static_assert(sizeof(d::Stats) == 20 && offsetof(d::Stats, paths) == 16);

#define VPT_FIELD(S, f) {#f, offsetof(d::S, f)}

std::map<std::string, StructLayout> device_layouts() {
  return {
      {"PushConstants",
       {sizeof(d::PushConstants),
        {VPT_FIELD(PushConstants, sample_count), VPT_FIELD(PushConstants, frame_seed),
         VPT_FIELD(PushConstants, seed_key), VPT_FIELD(PushConstants, max_bounces),
         VPT_FIELD(PushConstants, max_clamp), VPT_FIELD(PushConstants, flags),
         VPT_FIELD(PushConstants, samples_per_launch), VPT_FIELD(PushConstants, pad1)}}},
      {"Globals",
       {sizeof(d::Globals),
        {VPT_FIELD(Globals, camera_to_world), VPT_FIELD(Globals, inv_proj),
         VPT_FIELD(Globals, env_params), VPT_FIELD(Globals, counts)}}},
      {"DirectionalLight",
       {sizeof(d::DirectionalLight),
        {VPT_FIELD(DirectionalLight, direction), VPT_FIELD(DirectionalLight, irradiance)}}},
      {"Material",
       {sizeof(d::Material),
        {VPT_FIELD(Material, base_color), VPT_FIELD(Material, emissive),
         VPT_FIELD(Material, metallic), VPT_FIELD(Material, roughness),
         VPT_FIELD(Material, normal_scale), VPT_FIELD(Material, alpha_cutoff),
         VPT_FIELD(Material, alpha_mode), VPT_FIELD(Material, base_color_tex),
         VPT_FIELD(Material, metallic_roughness_tex), VPT_FIELD(Material, normal_tex),
         VPT_FIELD(Material, emissive_tex), VPT_FIELD(Material, double_sided),
         VPT_FIELD(Material, texcoord_sets), VPT_FIELD(Material, pad1),
         VPT_FIELD(Material, pad2), VPT_FIELD(Material, base_color_uv_u),
         VPT_FIELD(Material, base_color_uv_v), VPT_FIELD(Material, metallic_roughness_uv_u),
         VPT_FIELD(Material, metallic_roughness_uv_v), VPT_FIELD(Material, normal_uv_u),
         VPT_FIELD(Material, normal_uv_v), VPT_FIELD(Material, emissive_uv_u),
         VPT_FIELD(Material, emissive_uv_v)}}},
      {"InstanceInfo",
       {sizeof(d::InstanceInfo),
        {VPT_FIELD(InstanceInfo, geometry), VPT_FIELD(InstanceInfo, pad0),
         VPT_FIELD(InstanceInfo, pad1), VPT_FIELD(InstanceInfo, pad2)}}},
      {"GeometryInfo",
       {sizeof(d::GeometryInfo),
        {VPT_FIELD(GeometryInfo, vertices), VPT_FIELD(GeometryInfo, indices),
         VPT_FIELD(GeometryInfo, material), VPT_FIELD(GeometryInfo, vertex_count),
         VPT_FIELD(GeometryInfo, pad0), VPT_FIELD(GeometryInfo, pad1)}}},
      {"EnvAliasEntry",
       {sizeof(d::EnvAliasEntry),
        {VPT_FIELD(EnvAliasEntry, q), VPT_FIELD(EnvAliasEntry, alias),
         VPT_FIELD(EnvAliasEntry, pmf)}}},
      {"Stats",
       {sizeof(d::Stats),
        {VPT_FIELD(Stats, rays), VPT_FIELD(Stats, nan_samples), VPT_FIELD(Stats, inf_samples),
         VPT_FIELD(Stats, negative_samples), VPT_FIELD(Stats, paths)}}},
  };
}

#undef VPT_FIELD

std::map<std::string, uint32_t> device_constants() {
  return {{"VERTEX_FLOATS", d::VERTEX_FLOATS},
          {"ALPHA_MODE_OPAQUE", d::ALPHA_MODE_OPAQUE},
          {"ALPHA_MODE_MASK", d::ALPHA_MODE_MASK},
          {"ALPHA_MODE_BLEND", d::ALPHA_MODE_BLEND},
          {"PASS_FLAG_PER_FRAME", d::PASS_FLAG_PER_FRAME}};
}

}  // namespace vpt
