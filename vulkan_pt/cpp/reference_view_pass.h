// ReferenceViewPass: the progressive path-tracing pass over a GpuScene it is given. Owns the
// pipeline and its SBT, the descriptor sets, the sampler tables, the render targets, the
// accumulation state with its reset logic, and records trace_rays.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gpu_scene.h"
#include "rhi/context.h"
#include "rhi/descriptors.h"
#include "rhi/pipeline.h"
#include "rhi/resources.h"

namespace vpt {

enum class SamplerKind : uint32_t { Sobol = 0, Pcg = 1 };

struct PassSettings {
  // No defaults for the image size and the path length: the host sets every field from
  // RenderSettings (scenes/settings.py holds the defaults, DEFAULT_MAX_BOUNCES among them);
  // set_settings refuses a size left at 0.
  uint32_t width = 0;
  uint32_t height = 0;
  uint32_t max_bounces = 0;
  float max_clamp = 10.0f;  // 0 disables the firefly clamp
  bool env_sampling = true;
  bool directional_lights = false;  // resolved by the caller (seed: off while env sampling is on)
  SamplerKind sampler = SamplerKind::Sobol;
  uint32_t seed = 0;
  // false: per-frame mode, each frame overwrites the image with its own sample (sample indices
  // still advance); the accumulation test compares the running average against it.
  bool accumulate = true;
  // true: the environment by light sampling alone (PASS_FLAG_NEE_ONLY), for the technique
  // decomposition; false: MIS when env sampling is on, BRDF sampling alone when it is off.
  bool nee_only = false;
  // false: the aux albedo / normal images (OIDN's guides) are not written (WRITE_AUX off):
  // replicates and benchmarks never read them.
  bool aux = true;
  bool operator==(const PassSettings& o) const;
  bool operator!=(const PassSettings& o) const { return !(*this == o); }
};

// Everything that affects lighting; a change from one frame to the next resets accumulation.
struct FrameInputs {
  std::array<float, 16> camera_to_world{};  // column-major, as GLSL mat4
  std::array<float, 16> inv_proj{};
  float znear = 0.0f;
  float env_rotation_deg = 0.0f;
  float env_scale = 1.0f;
  std::vector<float> lights;  // device::DirectionalLight records, as floats
  PassSettings settings;
  bool operator==(const FrameInputs& o) const;
};

struct RenderStats {
  uint64_t frames = 0;
  uint64_t rays = 0;
  uint64_t paths = 0;
  uint64_t nan_samples = 0;
  uint64_t inf_samples = 0;
  uint64_t negative_samples = 0;
  double seconds = 0.0;
};

struct ShaderSet {  // SPIR-V of the five stages; any_hit may stay empty
  rhi::Spirv raygen, miss, shadow_miss, closest_hit, any_hit;
};

struct SamplerTables {
  std::vector<uint32_t> sobol_v;     // 128 dims x 32 direction numbers
  std::vector<uint32_t> blue_noise;  // 128 x 128 rotation offsets
};

// The most samples one ray-generation launch may render: beyond it a launch only grows longer
// (a display's watchdog may kill it) and no fixed cost is left to amortise.
constexpr uint32_t kMaxSamplesPerLaunch = 1024;

// Frames per launch when the caller leaves it open: 1 on a CPU device (lavapipe: a launch's
// fixed cost is small next to its paths, and the launches stay as they were); on a GPU, enough
// that a launch traces >= 2^20 paths, ceil(2^20 / pixels) capped at 256, which amortises the
// ~0.26 ms fixed cost of a launch and its barrier (docs/performance.md).
uint32_t default_samples_per_launch(bool cpu_device, uint32_t width, uint32_t height);

class ReferenceViewPass {
 public:
  // The scene must be built; the pass keeps it alive.
  ReferenceViewPass(std::shared_ptr<const GpuScene> scene, ShaderSet shaders,
                    SamplerTables tables);

  // ---- per-frame inputs ----
  void set_camera(const std::array<float, 16>& camera_to_world,
                  const std::array<float, 16>& inv_proj, float znear);
  void set_environment_transform(float rotation_deg, float scale);
  void set_lights(const std::vector<float>& lights);
  void set_settings(const PassSettings& s);
  const PassSettings& settings() const { return next_.settings; }

  // Renders `frames` frames of one sample per pixel each; returns what these frames did.
  // Launches of samples_per_launch() frames each, the last one the remainder.
  RenderStats render(uint32_t frames);
  // Samples (frames) per ray-generation launch, 1..kMaxSamplesPerLaunch; nullopt: the device's
  // default (default_samples_per_launch). The image is the same for any value (the raygen
  // gives each sample the random numbers of its own frame), so a change does not reset.
  void set_samples_per_launch(std::optional<uint32_t> k);
  std::optional<uint32_t> samples_per_launch_setting() const { return samples_per_launch_; }
  // What render() uses with the current settings and scene.
  uint32_t samples_per_launch() const;
  void reset() { force_reset_ = true; }
  uint32_t sample_count() const { return sample_count_; }
  uint32_t frame_seed() const { return frame_seed_; }
  void set_frame_seed(uint32_t s) { frame_seed_ = s; }  // tests of the [0, 1) bound
  void set_sample_count(uint32_t n);                     // tests of the [0, 1) bound

  std::vector<float> read_accumulation() const { return read_image(accumulation_); }
  std::vector<float> read_albedo() const { return read_image(albedo_); }
  std::vector<float> read_normal() const { return read_image(normal_); }
  std::vector<float> read_denoised() const { return read_image(denoised_); }
  void upload_denoised(const float* rgba, size_t floats);
  std::array<size_t, 2> image_size() const;  // width, height of the render targets

  // ---- introspection for --stats-json ----
  std::map<std::string, uint32_t> features() const;
  std::vector<std::string> stages() const;
  std::map<std::string, std::array<uint64_t, 3>> sbt_regions() const;  // offset, stride, size
  uint32_t recursion_depth() const;
  double pipeline_seconds() const { return pipeline_seconds_; }  // creation, summed over variants
  const GpuScene& scene() const { return *scene_; }
  std::shared_ptr<const GpuScene> shared_scene() const { return scene_; }

 private:
  void write_scene_descriptors();
  std::vector<uint32_t> specialization() const;
  void ensure_targets();
  void ensure_pipeline();
  void write_globals();
  void record_launch(VkCommandBuffer cmd, uint32_t sample_count, uint32_t frame_seed,
                     uint32_t samples);
  std::vector<float> read_image(const std::unique_ptr<rhi::Image>& img) const;

  std::shared_ptr<const GpuScene> scene_;
  std::shared_ptr<rhi::Context> ctx_;
  ShaderSet shaders_;
  rhi::Buffer lights_, blue_noise_, sobol_, stats_, globals_;

  rhi::DescriptorSetLayout set0_, set1_, set2_, set3_;
  rhi::PipelineLayout layout_;
  std::unique_ptr<rhi::DescriptorPool> pool_;
  rhi::RayTracingPipeline pipeline_;
  std::vector<uint32_t> pipeline_spec_;
  std::unique_ptr<rhi::Image> accumulation_, albedo_, normal_, denoised_;

  FrameInputs next_, previous_;
  bool have_previous_ = false;
  bool force_reset_ = true;
  std::optional<uint32_t> samples_per_launch_;
  uint32_t sample_count_ = 0;
  uint32_t frame_seed_ = 0;
  double pipeline_seconds_ = 0.0;
};

}  // namespace vpt
