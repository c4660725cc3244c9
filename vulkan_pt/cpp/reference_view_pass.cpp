#include "reference_view_pass.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "device_layouts.h"
#include "rhi/check.h"
#include "storage_buffer.h"

namespace vpt {

namespace {

constexpr VkShaderStageFlags kRtStages =
    VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_MISS_BIT_KHR |
    VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR | VK_SHADER_STAGE_ANY_HIT_BIT_KHR;
constexpr double kPi = 3.14159265358979323846;

constexpr uint32_t kLightFloats = sizeof(device::DirectionalLight) / sizeof(float);

uint32_t hash_u32(uint32_t x) {  // lowbias32 (Wellons): the seed key of a render
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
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

uint32_t default_samples_per_launch(bool cpu_device, uint32_t width, uint32_t height) {
  constexpr uint64_t kMinPathsPerLaunch = uint64_t(1) << 20;
  constexpr uint64_t kMaxDefault = 256;
  if (cpu_device) return 1;
  const uint64_t pixels = std::max<uint64_t>(1, uint64_t(width) * height);
  return static_cast<uint32_t>(
      std::clamp<uint64_t>((kMinPathsPerLaunch + pixels - 1) / pixels, 1, kMaxDefault));
}

bool PassSettings::operator==(const PassSettings& o) const {
  return width == o.width && height == o.height && max_bounces == o.max_bounces &&
         max_clamp == o.max_clamp && env_sampling == o.env_sampling &&
         directional_lights == o.directional_lights && sampler == o.sampler && seed == o.seed &&
         accumulate == o.accumulate && nee_only == o.nee_only && aux == o.aux;
}

bool FrameInputs::operator==(const FrameInputs& o) const {
  return camera_to_world == o.camera_to_world && inv_proj == o.inv_proj && znear == o.znear &&
         env_rotation_deg == o.env_rotation_deg && env_scale == o.env_scale &&
         lights == o.lights && settings == o.settings;
}

ReferenceViewPass::ReferenceViewPass(std::shared_ptr<const GpuScene> scene, ShaderSet shaders,
                                     SamplerTables tables)
    : scene_(std::move(scene)), shaders_(std::move(shaders)) {
  if (!scene_ || !scene_->built()) throw std::logic_error("the pass needs a built GpuScene");
  if (tables.sobol_v.size() != 128 * 32) throw std::invalid_argument("Sobol table must be 128 x 32");
  if (tables.blue_noise.size() != 128 * 128) {
    throw std::invalid_argument("blue noise must be 128 x 128");
  }
  ctx_ = scene_->shared_context();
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
  stats_ = rhi::Buffer(c, sizeof(device::Stats), kStorageUsage);
  lights_ = storage_buffer(c, nullptr, 0);  // a placeholder until set_lights
  sobol_ = storage_buffer(c, tables.sobol_v.data(), tables.sobol_v.size() * 4);
  blue_noise_ = storage_buffer(c, tables.blue_noise.data(), tables.blue_noise.size() * 4);
  write_scene_descriptors();
}

void ReferenceViewPass::write_scene_descriptors() {
  const auto& c = *ctx_;
  const auto& sc = *scene_;
  const uint32_t texture_count = sc.texture_count();
  pool_ = std::make_unique<rhi::DescriptorPool>(c, std::vector<const rhi::DescriptorSetLayout*>{
                                                       &set0_, &set1_, &set2_},
                                                std::vector<uint32_t>{0, texture_count, 0});
  rhi::DescriptorWriter w0;
  w0.buffer(0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, globals_.handle())
      .buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, lights_.handle())
      .buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, sc.materials())
      .buffer(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, sc.instance_info())
      .acceleration_structure(4, sc.tlas())
      .buffer(5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, sc.geometry_info())
      .buffer(6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, sc.env_alias())
      .buffer(7, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, sc.env_radiance())
      .buffer(8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, blue_noise_.handle());
  w0.update(c.device(), pool_->sets()[0]);
  if (texture_count) {
    rhi::DescriptorWriter w1;
    w1.sampled_images(0, sc.texture_views(), sc.texture_samplers());
    w1.update(c.device(), pool_->sets()[1]);
  }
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
    rhi::DescriptorWriter w;
    w.buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, lights_.handle());
    w.update(ctx_->device(), pool_->sets()[0]);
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

void ReferenceViewPass::set_samples_per_launch(std::optional<uint32_t> k) {
  if (k && (*k == 0 || *k > kMaxSamplesPerLaunch)) {
    throw std::invalid_argument("samples_per_launch must be within 1.." +
                                std::to_string(kMaxSamplesPerLaunch) + ", got " +
                                std::to_string(*k));
  }
  samples_per_launch_ = k;
}

uint32_t ReferenceViewPass::samples_per_launch() const {
  // The any-hit's alpha coin hashes pc.frame_seed and has no payload to learn the launch's
  // sample from (shadow rays carry another payload): alpha scenes keep one sample per launch.
  if (scene_->has_alpha()) return 1;
  if (samples_per_launch_) return *samples_per_launch_;
  const auto& s = next_.settings;
  return default_samples_per_launch(ctx_->is_cpu(), s.width, s.height);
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
  const auto& sc = *scene_;
  return {
      sc.has_env() ? 1u : 0u,                                            // HAS_ENV
      (sc.has_env() && sc.env_nee_possible() && s.env_sampling) ? 1u : 0u,  // ENV_NEE
      (s.directional_lights && light_count > 0) ? 1u : 0u,               // HAS_LIGHTS
      sc.texture_count() > 0 ? 1u : 0u,                                  // HAS_TEXTURES
      sc.has_alpha() ? 1u : 0u,                                          // HAS_ALPHA
      s.sampler == SamplerKind::Pcg ? 1u : 0u,                           // USE_PCG
      s.aux ? 1u : 0u,                                                   // WRITE_AUX
      sc.has_normal_textures() ? 1u : 0u,                                // HAS_NORMAL_TEXTURES
      sc.has_emissive_textures() ? 1u : 0u,                              // HAS_EMISSIVE_TEXTURES
  };
}

std::map<std::string, uint32_t> ReferenceViewPass::features() const {
  const auto spec = specialization();
  return {{"HAS_ENV", spec[0]},      {"ENV_NEE", spec[1]},   {"HAS_LIGHTS", spec[2]},
          {"HAS_TEXTURES", spec[3]}, {"HAS_ALPHA", spec[4]}, {"USE_PCG", spec[5]},
          {"WRITE_AUX", spec[6]}, {"HAS_NORMAL_TEXTURES", spec[7]},
          {"HAS_EMISSIVE_TEXTURES", spec[8]}};
}

void ReferenceViewPass::ensure_pipeline() {
  const auto spec = specialization();
  if (pipeline_.handle() && spec == pipeline_spec_) return;
  rhi::RtPipelineDesc desc;
  desc.raygen = shaders_.raygen;
  desc.miss = {shaders_.miss, shaders_.shadow_miss};
  desc.closest_hit = shaders_.closest_hit;
  // No any-hit stage at all in opaque-only scenes.
  if (scene_->has_alpha()) desc.any_hit = shaders_.any_hit;
  desc.specialization = spec;
  desc.max_recursion_depth = 2;  // raygen -> closest-hit -> shadow ray
  const auto t0 = std::chrono::steady_clock::now();
  pipeline_ = rhi::RayTracingPipeline(*ctx_, layout_, desc);
  pipeline_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
  g.counts = {scene_->env_width(), scene_->env_height(),
              static_cast<uint32_t>(next_.lights.size() / kLightFloats), scene_->texture_count()};
  globals_.upload(&g, sizeof(g));
}

void ReferenceViewPass::record_launch(VkCommandBuffer cmd, uint32_t sample_count,
                                      uint32_t frame_seed, uint32_t samples) {
  const auto& s = next_.settings;
  device::PushConstants pc{};
  pc.sample_count = sample_count;
  pc.frame_seed = frame_seed;
  pc.seed_key = hash_u32(s.seed ^ 0xA511E9B3u);
  pc.max_bounces = s.max_bounces;
  pc.max_clamp = s.max_clamp;
  pc.flags = (s.accumulate ? 0u : device::PASS_FLAG_PER_FRAME) |
             (s.nee_only ? device::PASS_FLAG_NEE_ONLY : 0u);
  pc.samples_per_launch = samples;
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
  const uint32_t per_launch = samples_per_launch();
  auto t0 = std::chrono::steady_clock::now();
  ctx_->submit_and_wait([&](VkCommandBuffer cmd) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, pipeline_.handle());
    VkDescriptorSet sets[3] = {pool_->sets()[0], pool_->sets()[1], pool_->sets()[2]};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, layout_.handle(), 0, 3,
                            sets, 0, nullptr);
    for (uint32_t f = 0; f < frames;) {
      const uint32_t k = std::min(per_launch, frames - f);
      record_launch(cmd, first_sample + f, first_seed + f, k);
      f += k;
    }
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
