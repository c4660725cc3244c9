// Shader modules, pipeline layouts, the ray-tracing pipeline with its shader binding table,
// and compute pipelines (the kernel harness).
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>
#include <vector>

#include "rhi/context.h"
#include "rhi/descriptors.h"
#include "rhi/resources.h"

namespace rhi {

using Spirv = std::vector<uint32_t>;

class ShaderModule {
 public:
  ShaderModule(const Context& ctx, const Spirv& code);
  ~ShaderModule();
  ShaderModule(const ShaderModule&) = delete;
  ShaderModule& operator=(const ShaderModule&) = delete;
  VkShaderModule handle() const { return module_; }

 private:
  VkDevice device_;
  VkShaderModule module_ = VK_NULL_HANDLE;
};

// uint32 specialization constants with ids 0..n-1, shared by every stage of a pipeline.
struct Specialization {
  std::vector<uint32_t> values;
  std::vector<VkSpecializationMapEntry> entries;
  VkSpecializationInfo info{};
  explicit Specialization(std::vector<uint32_t> v);
  Specialization(const Specialization&) = delete;
  Specialization& operator=(const Specialization&) = delete;
};

class PipelineLayout {
 public:
  PipelineLayout() = default;
  PipelineLayout(const Context& ctx, const std::vector<const DescriptorSetLayout*>& sets,
                 uint32_t push_constant_bytes, VkShaderStageFlags stages);
  ~PipelineLayout() { release(); }
  PipelineLayout(PipelineLayout&& o) noexcept { *this = std::move(o); }
  PipelineLayout& operator=(PipelineLayout&& o) noexcept;
  PipelineLayout(const PipelineLayout&) = delete;
  PipelineLayout& operator=(const PipelineLayout&) = delete;
  VkPipelineLayout handle() const { return layout_; }

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
};

// The seed's RTPipelineDesc: raygen (1), miss (environment, shadow), one triangle hit group of
// closest-hit + optional any-hit.
struct RtPipelineDesc {
  Spirv raygen;
  std::vector<Spirv> miss;
  Spirv closest_hit;
  Spirv any_hit;  // empty: the hit group has no any-hit shader (opaque-only scenes)
  std::vector<uint32_t> specialization;
  uint32_t max_recursion_depth = 2;
};

struct SbtRegion {
  VkStridedDeviceAddressRegionKHR region{};
  uint32_t entries = 0;
};

class RayTracingPipeline {
 public:
  RayTracingPipeline() = default;
  RayTracingPipeline(const Context& ctx, const PipelineLayout& layout, const RtPipelineDesc& desc);
  ~RayTracingPipeline() { release(); }
  RayTracingPipeline(RayTracingPipeline&& o) noexcept { *this = std::move(o); }
  RayTracingPipeline& operator=(RayTracingPipeline&& o) noexcept;
  RayTracingPipeline(const RayTracingPipeline&) = delete;
  RayTracingPipeline& operator=(const RayTracingPipeline&) = delete;

  VkPipeline handle() const { return pipeline_; }
  const SbtRegion& raygen() const { return raygen_; }
  const SbtRegion& miss() const { return miss_; }
  const SbtRegion& hit() const { return hit_; }
  const SbtRegion& callable() const { return callable_; }
  uint32_t recursion_depth() const { return recursion_depth_; }
  std::vector<std::string> stage_names() const { return stage_names_; }

 private:
  void release();
  void build_sbt(const Context& ctx, uint32_t group_count);
  VkDevice device_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Buffer sbt_;
  SbtRegion raygen_, miss_, hit_, callable_;
  uint32_t recursion_depth_ = 0;
  std::vector<std::string> stage_names_;
};

class ComputePipeline {
 public:
  ComputePipeline() = default;
  ComputePipeline(const Context& ctx, const PipelineLayout& layout, const Spirv& code,
                  const std::vector<uint32_t>& specialization);
  ~ComputePipeline() { release(); }
  ComputePipeline(ComputePipeline&& o) noexcept { *this = std::move(o); }
  ComputePipeline& operator=(ComputePipeline&& o) noexcept;
  ComputePipeline(const ComputePipeline&) = delete;
  ComputePipeline& operator=(const ComputePipeline&) = delete;
  VkPipeline handle() const { return pipeline_; }

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace rhi
