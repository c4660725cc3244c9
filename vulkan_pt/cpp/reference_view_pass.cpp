#include "reference_view_pass.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "device_layouts.h"
#include "morton.h"
#include "rhi/check.h"

namespace vpt {

namespace {

constexpr VkShaderStageFlags kRtStages =
    VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_MISS_BIT_KHR |
    VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR | VK_SHADER_STAGE_ANY_HIT_BIT_KHR;
constexpr VkBufferUsageFlags kStorage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;
constexpr double kPi = 3.14159265358979323846;

using device::VERTEX_FLOATS;
constexpr uint32_t kLightFloats = sizeof(device::DirectionalLight) / sizeof(float);

uint32_t hash_u32(uint32_t x) {  // lowbias32 (Wellons): the seed key of a render
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

VkSamplerAddressMode gltf_wrap(uint32_t mode) {
  switch (mode) {
    case 33071: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    case 33648: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
    default: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
  }
}

rhi::Buffer storage_buffer(const rhi::Context& ctx, const void* data, size_t bytes) {
  rhi::Buffer b(ctx, bytes > 0 ? bytes : 16, kStorage);
  if (bytes) b.upload(data, bytes);
  return b;
}

void shader_barrier(VkCommandBuffer cmd) {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR,
                       VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR, 0, 1, &mb, 0, nullptr, 0,
                       nullptr);
}

}  // namespace

bool PassSettings::operator==(const PassSettings& o) const {
  return width == o.width && height == o.height && max_bounces == o.max_bounces &&
         max_clamp == o.max_clamp && env_sampling == o.env_sampling &&
         directional_lights == o.directional_lights && sampler == o.sampler && seed == o.seed &&
         accumulate == o.accumulate;
}

bool FrameInputs::operator==(const FrameInputs& o) const {
  return camera_to_world == o.camera_to_world && inv_proj == o.inv_proj && znear == o.znear &&
         env_rotation_deg == o.env_rotation_deg && env_scale == o.env_scale &&
         lights == o.lights && settings == o.settings;
}

ReferenceViewPass::ReferenceViewPass(std::shared_ptr<rhi::Context> ctx, ShaderSet shaders)
    : ctx_(std::move(ctx)), shaders_(std::move(shaders)) {
  const auto& c = *ctx_;
  using rhi::Binding;
  set0_ = rhi::DescriptorSetLayout(
      c,
      {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER},
       {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
       {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
       {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
       {4, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR},
       {5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
       {6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
       {7, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
       {8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}},
      kRtStages, false);
  set1_ = rhi::DescriptorSetLayout(
      c, {{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4096, true}}, kRtStages, false);
  set2_ = rhi::DescriptorSetLayout(c, {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE}}, kRtStages, false);
  set3_ = rhi::DescriptorSetLayout(c,
                                   {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE},
                                    {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE},
                                    {2, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE},
                                    {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                    {4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}},
                                   kRtStages, true);
  layout_ = rhi::PipelineLayout(c, {&set0_, &set1_, &set2_, &set3_}, sizeof(device::PushConstants),
                                kRtStages);
  globals_ = rhi::Buffer(c, sizeof(device::Globals), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
  stats_ = rhi::Buffer(c, sizeof(device::Stats), kStorage);
  // Placeholders so every binding is valid even when the scene has none of a kind.
  lights_ = storage_buffer(c, nullptr, 0);
  env_rgb_ = storage_buffer(c, nullptr, 0);
  env_alias_ = storage_buffer(c, nullptr, 0);
}

uint32_t ReferenceViewPass::add_mesh(const float* vertices, uint32_t vertex_count,
                                     const uint32_t* indices, uint32_t triangle_count,
                                     uint32_t material, bool opaque) {
  if (built_) throw std::logic_error("add_mesh after build()");
  if (vertex_count == 0 || triangle_count == 0) throw std::invalid_argument("empty mesh");
  for (size_t i = 0; i < size_t(triangle_count) * 3; ++i) {
    if (indices[i] >= vertex_count) throw std::invalid_argument("mesh index out of range");
  }
  Mesh m;
  m.material = material;
  m.vertex_count = vertex_count;
  std::vector<uint32_t> sorted(indices, indices + size_t(triangle_count) * 3);
  sort_triangles_morton(vertices, VERTEX_FLOATS, sorted.data(), triangle_count);
  const size_t vbytes = size_t(vertex_count) * VERTEX_FLOATS * sizeof(float);
  const VkBufferUsageFlags geom_usage =
      kStorage | VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR;
  m.vertices = rhi::Buffer(*ctx_, vbytes, geom_usage);
  m.vertices.upload(vertices, vbytes);
  m.indices = rhi::Buffer(*ctx_, sorted.size() * sizeof(uint32_t), geom_usage);
  m.indices.upload(sorted.data(), sorted.size() * sizeof(uint32_t));
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (uint32_t i = 0; i < vertex_count; ++i) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(vertices[size_t(i) * VERTEX_FLOATS + a]));
      hi[a] = std::max(hi[a], double(vertices[size_t(i) * VERTEX_FLOATS + a]));
    }
  }
  for (int a = 0; a < 3; ++a) m.bounds_centre[a] = float(0.5 * (lo[a] + hi[a]));
  rhi::TriangleGeometry g;
  g.vertices = m.vertices.address();
  g.vertex_stride = VERTEX_FLOATS * sizeof(float);
  g.vertex_count = vertex_count;
  g.indices = m.indices.address();
  g.triangle_count = triangle_count;
  g.opaque = opaque;
  has_alpha_ = has_alpha_ || !opaque;
  auto t0 = std::chrono::steady_clock::now();
  m.blas = rhi::AccelerationStructure::build_blas(*ctx_, {g});
  blas_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  meshes_.push_back(std::move(m));
  return static_cast<uint32_t>(meshes_.size() - 1);
}

void ReferenceViewPass::add_instance(uint32_t mesh, const float* to_world_3x4) {
  if (built_) throw std::logic_error("add_instance after build()");
  if (mesh >= meshes_.size()) throw std::out_of_range("instance of an unknown mesh");
  InstanceRec r{mesh, {}};
  std::memcpy(r.to_world.data(), to_world_3x4, sizeof(float) * 12);
  instances_.push_back(r);
}

void ReferenceViewPass::set_materials(const void* data, size_t bytes) {
  if (bytes % sizeof(device::Material) != 0) {
    throw std::invalid_argument("materials must be " + std::to_string(sizeof(device::Material)) +
                                "-byte Material records");
  }
  materials_ = storage_buffer(*ctx_, data, bytes);
}

uint32_t ReferenceViewPass::add_texture(const uint8_t* rgba8, const TextureDesc& d) {
  if (built_) throw std::logic_error("add_texture after build()");
  rhi::Image img(*ctx_, d.width, d.height,
                 d.srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM,
                 VK_IMAGE_USAGE_SAMPLED_BIT);
  img.upload(*ctx_, rgba8, size_t(d.width) * d.height * 4);
  auto key = std::make_pair(d.wrap_s, d.wrap_t);
  auto it = sampler_cache_.find(key);
  if (it == sampler_cache_.end()) {
    samplers_.emplace_back(*ctx_, gltf_wrap(d.wrap_s), gltf_wrap(d.wrap_t));
    it = sampler_cache_.emplace(key, uint32_t(samplers_.size() - 1)).first;
  }
  texture_sampler_.push_back(it->second);
  textures_.push_back(std::move(img));
  return static_cast<uint32_t>(textures_.size() - 1);
}

void ReferenceViewPass::set_environment(const float* rgb, uint32_t width, uint32_t height,
                                        const float* alias_q, const uint32_t* alias_idx,
                                        const float* pmf, bool nee_possible) {
  if (built_) throw std::logic_error("set_environment after build()");
  const size_t n = size_t(width) * height;
  env_rgb_ = storage_buffer(*ctx_, rgb, n * 3 * sizeof(float));
  std::vector<device::EnvAliasEntry> packed(n);
  for (size_t i = 0; i < n; ++i) packed[i] = {alias_q[i], alias_idx[i], pmf[i]};
  env_alias_ = storage_buffer(*ctx_, packed.data(), packed.size() * sizeof(packed[0]));
  env_width_ = width;
  env_height_ = height;
  has_env_ = true;
  env_nee_possible_ = nee_possible;
}

void ReferenceViewPass::set_sampler_tables(const uint32_t* sobol_v, size_t sobol_count,
                                           const uint32_t* blue_noise, size_t blue_noise_count) {
  if (sobol_count != 128 * 32) throw std::invalid_argument("Sobol table must be 128 x 32");
  if (blue_noise_count != 128 * 128) throw std::invalid_argument("blue noise must be 128 x 128");
  sobol_ = storage_buffer(*ctx_, sobol_v, sobol_count * 4);
  blue_noise_ = storage_buffer(*ctx_, blue_noise, blue_noise_count * 4);
}

void ReferenceViewPass::build() {
  if (built_) throw std::logic_error("build() twice");
  if (!sobol_) throw std::logic_error("set_sampler_tables before build()");
  if (!materials_) throw std::logic_error("set_materials before build()");
  const auto& c = *ctx_;
  // TLAS instances in Morton order of their bounds' centres; the custom index keeps the
  // original instance index so that shading data stays addressable.
  std::vector<float> centres;
  for (const auto& inst : instances_) {
    const auto& m = meshes_[inst.mesh];
    const auto& t = inst.to_world;
    for (int r = 0; r < 3; ++r) {
      centres.push_back(t[r * 4 + 0] * m.bounds_centre[0] + t[r * 4 + 1] * m.bounds_centre[1] +
                        t[r * 4 + 2] * m.bounds_centre[2] + t[r * 4 + 3]);
    }
  }
  const auto order = morton_order(centres.data(), instances_.size());
  std::vector<VkAccelerationStructureInstanceKHR> vk_instances;
  std::vector<device::InstanceInfo> infos;
  for (uint32_t k : order) {
    const auto& inst = instances_[k];
    VkAccelerationStructureInstanceKHR vi{};
    std::memcpy(&vi.transform, inst.to_world.data(), sizeof(float) * 12);
    vi.instanceCustomIndex = k;
    vi.mask = 0xFF;
    vi.instanceShaderBindingTableRecordOffset = 0;
    vi.accelerationStructureReference = meshes_[inst.mesh].blas.address();
    vk_instances.push_back(vi);
  }
  for (const auto& inst : instances_) infos.push_back({inst.mesh, 0, 0, 0});
  for (const auto& inst : instances_) {
    triangles_ += meshes_[inst.mesh].indices.size() / (3 * sizeof(uint32_t));
  }
  // An empty scene still gets a valid (empty) TLAS: the spec allows zero instances.
  tlas_ = rhi::AccelerationStructure::build_tlas(c, vk_instances);
  instance_info_ = storage_buffer(c, infos.data(), infos.size() * sizeof(device::InstanceInfo));
  std::vector<device::GeometryInfo> geoms;
  for (const auto& m : meshes_) {
    geoms.push_back(
        {m.vertices.address(), m.indices.address(), m.material, m.vertex_count, 0, 0});
  }
  geometry_info_ = storage_buffer(c, geoms.data(), geoms.size() * sizeof(device::GeometryInfo));

  const uint32_t texture_count = static_cast<uint32_t>(textures_.size());
  pool_ = std::make_unique<rhi::DescriptorPool>(c, std::vector<const rhi::DescriptorSetLayout*>{
                                                       &set0_, &set1_, &set2_},
                                                std::vector<uint32_t>{0, texture_count, 0});
  rhi::DescriptorWriter w0;
  w0.buffer(0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, globals_.handle())
      .buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, lights_.handle())
      .buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, materials_.handle())
      .buffer(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, instance_info_.handle())
      .acceleration_structure(4, tlas_.handle())
      .buffer(5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, geometry_info_.handle())
      .buffer(6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, env_alias_.handle())
      .buffer(7, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, env_rgb_.handle())
      .buffer(8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, blue_noise_.handle());
  w0.update(c.device(), pool_->sets()[0]);
  if (texture_count) {
    std::vector<VkImageView> views;
    std::vector<VkSampler> samplers;
    for (uint32_t i = 0; i < texture_count; ++i) {
      views.push_back(textures_[i].view());
      samplers.push_back(samplers_[texture_sampler_[i]].handle());
    }
    rhi::DescriptorWriter w1;
    w1.sampled_images(0, views, samplers);
    w1.update(c.device(), pool_->sets()[1]);
  }
  built_ = true;
}

void ReferenceViewPass::set_camera(const std::array<float, 16>& camera_to_world,
                                   const std::array<float, 16>& inv_proj, float znear) {
  next_.camera_to_world = camera_to_world;
  next_.inv_proj = inv_proj;
  next_.znear = znear;
}

void ReferenceViewPass::set_environment_transform(float rotation_deg, float scale) {
  next_.env_rotation_deg = rotation_deg;
  next_.env_scale = scale;
}

void ReferenceViewPass::set_lights(const std::vector<float>& lights) {
  if (lights.size() % kLightFloats != 0) {
    throw std::invalid_argument("lights must be DirectionalLight records of " +
                                std::to_string(kLightFloats) + " floats");
  }
  next_.lights = lights;
  const size_t bytes = lights.size() * sizeof(float);
  if (bytes > lights_.size()) {  // grow: a new buffer, re-pointed in set 0
    lights_ = storage_buffer(*ctx_, lights.data(), bytes);
    if (built_) {
      rhi::DescriptorWriter w;
      w.buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, lights_.handle());
      w.update(ctx_->device(), pool_->sets()[0]);
    }
  } else {
    lights_.upload(lights.data(), bytes);
  }
}

void ReferenceViewPass::set_settings(const PassSettings& s) {
  if (s.width == 0 || s.height == 0 || s.width > 16384 || s.height > 16384) {
    throw std::invalid_argument("image size must be within 1..16384");
  }
  if (s.max_bounces > 64) throw std::invalid_argument("max_bounces must be <= 64");
  next_.settings = s;
}

void ReferenceViewPass::set_sample_count(uint32_t n) {
  sample_count_ = n;
  force_reset_ = false;
  previous_ = next_;
  have_previous_ = true;
}

std::vector<uint32_t> ReferenceViewPass::specialization() const {
  const auto& s = next_.settings;
  const uint32_t light_count = static_cast<uint32_t>(next_.lights.size() / kLightFloats);
  return {
      has_env_ ? 1u : 0u,                                        // HAS_ENV
      (has_env_ && env_nee_possible_ && s.env_sampling) ? 1u : 0u,  // ENV_NEE
      (s.directional_lights && light_count > 0) ? 1u : 0u,       // HAS_LIGHTS
      textures_.empty() ? 0u : 1u,                               // HAS_TEXTURES
      has_alpha_ ? 1u : 0u,                                      // HAS_ALPHA
      s.sampler == SamplerKind::Pcg ? 1u : 0u,                   // USE_PCG
  };
}

std::map<std::string, uint32_t> ReferenceViewPass::features() const {
  const auto spec = specialization();
  return {{"HAS_ENV", spec[0]},      {"ENV_NEE", spec[1]},   {"HAS_LIGHTS", spec[2]},
          {"HAS_TEXTURES", spec[3]}, {"HAS_ALPHA", spec[4]}, {"USE_PCG", spec[5]}};
}

void ReferenceViewPass::ensure_pipeline() {
  const auto spec = specialization();
  if (pipeline_.handle() && spec == pipeline_spec_) return;
  rhi::RtPipelineDesc desc;
  desc.raygen = shaders_.raygen;
  desc.miss = {shaders_.miss, shaders_.shadow_miss};
  desc.closest_hit = shaders_.closest_hit;
  // No any-hit stage at all in opaque-only scenes.
  if (has_alpha_) desc.any_hit = shaders_.any_hit;
  desc.specialization = spec;
  desc.max_recursion_depth = 2;  // raygen -> closest-hit -> shadow ray
  pipeline_ = rhi::RayTracingPipeline(*ctx_, layout_, desc);
  pipeline_spec_ = spec;
}

void ReferenceViewPass::ensure_targets() {
  const auto& s = next_.settings;
  if (accumulation_ && accumulation_->width() == s.width && accumulation_->height() == s.height) {
    return;
  }
  auto make = [&] {
    return std::make_unique<rhi::Image>(*ctx_, s.width, s.height, VK_FORMAT_R32G32B32A32_SFLOAT,
                                        VK_IMAGE_USAGE_STORAGE_BIT);
  };
  accumulation_ = make();
  albedo_ = make();
  normal_ = make();
  denoised_ = make();
  rhi::DescriptorWriter w2;
  w2.storage_image(0, denoised_->view());
  w2.update(ctx_->device(), pool_->sets()[2]);
}

void ReferenceViewPass::write_globals() {
  device::Globals g{};
  std::memcpy(g.camera_to_world.m, next_.camera_to_world.data(), sizeof(g.camera_to_world));
  std::memcpy(g.inv_proj.m, next_.inv_proj.data(), sizeof(g.inv_proj));
  const double rot = double(next_.env_rotation_deg) * kPi / 180.0;
  g.env_params = {float(std::cos(rot)), float(std::sin(rot)), next_.env_scale, next_.znear};
  g.counts = {env_width_, env_height_, static_cast<uint32_t>(next_.lights.size() / kLightFloats),
              static_cast<uint32_t>(textures_.size())};
  globals_.upload(&g, sizeof(g));
}

void ReferenceViewPass::record_frame(VkCommandBuffer cmd, uint32_t sample_count,
                                     uint32_t frame_seed) {
  const auto& s = next_.settings;
  device::PushConstants pc{};
  pc.sample_count = sample_count;
  pc.frame_seed = frame_seed;
  pc.seed_key = hash_u32(s.seed ^ 0xA511E9B3u);
  pc.max_bounces = s.max_bounces;
  pc.max_clamp = s.max_clamp;
  pc.flags = s.accumulate ? 0u : device::PASS_FLAG_PER_FRAME;
  vkCmdPushConstants(cmd, layout_.handle(), kRtStages, 0, sizeof(pc), &pc);
  rhi::DescriptorWriter w3;
  w3.storage_image(0, accumulation_->view())
      .storage_image(1, albedo_->view())
      .storage_image(2, normal_->view())
      .buffer(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, sobol_.handle())
      .buffer(4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, stats_.handle());
  auto writes = w3.writes(VK_NULL_HANDLE);
  ctx_->rt().cmd_push_descriptor_set(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR,
                                     layout_.handle(), 3, static_cast<uint32_t>(writes.size()),
                                     writes.data());
  ctx_->rt().cmd_trace_rays(cmd, &pipeline_.raygen().region, &pipeline_.miss().region,
                            &pipeline_.hit().region, &pipeline_.callable().region, s.width,
                            s.height, 1);
  shader_barrier(cmd);
}

RenderStats ReferenceViewPass::render(uint32_t frames) {
  if (!built_) throw std::logic_error("render before build()");
  RenderStats stats;
  if (frames == 0) return stats;
  // Reset on any change that affects lighting, detected against the previous frame's inputs.
  if (force_reset_ || !have_previous_ || !(next_ == previous_)) sample_count_ = 0;
  force_reset_ = false;
  ensure_targets();
  ensure_pipeline();
  write_globals();
  device::Stats zero{};
  stats_.upload(&zero, sizeof(zero));
  const uint32_t first_sample = sample_count_;
  const uint32_t first_seed = frame_seed_;
  auto t0 = std::chrono::steady_clock::now();
  ctx_->submit_and_wait([&](VkCommandBuffer cmd) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, pipeline_.handle());
    VkDescriptorSet sets[3] = {pool_->sets()[0], pool_->sets()[1], pool_->sets()[2]};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, layout_.handle(), 0, 3,
                            sets, 0, nullptr);
    for (uint32_t f = 0; f < frames; ++f) record_frame(cmd, first_sample + f, first_seed + f);
  });
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  device::Stats got{};
  stats_.download(&got, sizeof(got));
  stats.frames = frames;
  stats.rays = got.rays;
  stats.paths = got.paths;
  stats.nan_samples = got.nan_samples;
  stats.inf_samples = got.inf_samples;
  stats.negative_samples = got.negative_samples;
  sample_count_ += frames;
  frame_seed_ += frames;
  previous_ = next_;
  have_previous_ = true;
  return stats;
}

std::array<size_t, 2> ReferenceViewPass::image_size() const {
  if (!accumulation_) throw std::logic_error("no image before the first render");
  return {accumulation_->width(), accumulation_->height()};
}

std::vector<float> ReferenceViewPass::read_image(const std::unique_ptr<rhi::Image>& img) const {
  if (!img) throw std::logic_error("no image before the first render");
  std::vector<float> out(size_t(img->width()) * img->height() * 4);
  img->download(*ctx_, out.data(), out.size() * sizeof(float));
  return out;
}

void ReferenceViewPass::upload_denoised(const float* rgba, size_t floats) {
  if (!denoised_) throw std::logic_error("upload_denoised before the first render");
  denoised_->upload(*ctx_, rgba, floats * sizeof(float));
}

std::vector<std::string> ReferenceViewPass::stages() const { return pipeline_.stage_names(); }

std::map<std::string, std::array<uint64_t, 3>> ReferenceViewPass::sbt_regions() const {
  auto row = [&](const rhi::SbtRegion& r) {
    const uint64_t base = pipeline_.raygen().region.deviceAddress;
    return std::array<uint64_t, 3>{r.region.size ? r.region.deviceAddress - base : 0,
                                   r.region.stride, r.region.size};
  };
  return {{"raygen", row(pipeline_.raygen())},
          {"miss", row(pipeline_.miss())},
          {"hit", row(pipeline_.hit())},
          {"callable", row(pipeline_.callable())}};
}

uint32_t ReferenceViewPass::recursion_depth() const { return pipeline_.recursion_depth(); }

}  // namespace vpt
