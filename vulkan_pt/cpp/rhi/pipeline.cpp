#include "rhi/pipeline.h"

#include <memory>
#include <stdexcept>
#include <utility>

#include "rhi/check.h"

namespace rhi {

namespace {

uint32_t align_up(uint32_t v, uint32_t a) { return a ? (v + a - 1) / a * a : v; }

}  // namespace

ShaderModule::ShaderModule(const Context& ctx, const Spirv& code) : device_(ctx.device()) {
  if (code.empty()) throw std::invalid_argument("empty SPIR-V module");
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = code.size() * sizeof(uint32_t);
  ci.pCode = code.data();
  VK_CHECK(vkCreateShaderModule(device_, &ci, nullptr, &module_));
}

ShaderModule::~ShaderModule() {
  if (module_) vkDestroyShaderModule(device_, module_, nullptr);
}

Specialization::Specialization(std::vector<uint32_t> v) : values(std::move(v)) {
  for (uint32_t i = 0; i < values.size(); ++i) {
    entries.push_back({i, i * uint32_t(sizeof(uint32_t)), sizeof(uint32_t)});
  }
  info.mapEntryCount = static_cast<uint32_t>(entries.size());
  info.pMapEntries = entries.data();
  info.dataSize = values.size() * sizeof(uint32_t);
  info.pData = values.data();
}

PipelineLayout::PipelineLayout(const Context& ctx,
                               const std::vector<const DescriptorSetLayout*>& sets,
                               uint32_t push_constant_bytes, VkShaderStageFlags stages)
    : device_(ctx.device()) {
  std::vector<VkDescriptorSetLayout> handles;
  for (auto* s : sets) handles.push_back(s->handle());
  VkPushConstantRange range{stages, 0, push_constant_bytes};
  VkPipelineLayoutCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  ci.setLayoutCount = static_cast<uint32_t>(handles.size());
  ci.pSetLayouts = handles.data();
  ci.pushConstantRangeCount = push_constant_bytes ? 1 : 0;
  ci.pPushConstantRanges = &range;
  VK_CHECK(vkCreatePipelineLayout(device_, &ci, nullptr, &layout_));
}

PipelineLayout& PipelineLayout::operator=(PipelineLayout&& o) noexcept {
  if (this != &o) {
    release();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    layout_ = std::exchange(o.layout_, VK_NULL_HANDLE);
  }
  return *this;
}

void PipelineLayout::release() {
  if (layout_) vkDestroyPipelineLayout(device_, layout_, nullptr);
  layout_ = VK_NULL_HANDLE;
}

RayTracingPipeline::RayTracingPipeline(const Context& ctx, const PipelineLayout& layout,
                                       const RtPipelineDesc& desc)
    : device_(ctx.device()) {
  // Raygen traces primary/bounce rays (depth 1) and closest-hit traces shadow rays (depth 2):
  // the seed's "max recursion depth 1" would make those shadow rays undefined behaviour.
  if (desc.max_recursion_depth > ctx.rt_props().max_recursion_depth) {
    throw std::runtime_error("pipeline needs ray recursion depth " +
                             std::to_string(desc.max_recursion_depth) + " but the device allows " +
                             std::to_string(ctx.rt_props().max_recursion_depth));
  }
  recursion_depth_ = desc.max_recursion_depth;
  Specialization spec(desc.specialization);
  std::vector<std::unique_ptr<ShaderModule>> modules;
  std::vector<VkPipelineShaderStageCreateInfo> stages;
  auto add_stage = [&](const Spirv& code, VkShaderStageFlagBits stage, const char* name) {
    modules.push_back(std::make_unique<ShaderModule>(ctx, code));
    VkPipelineShaderStageCreateInfo s{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    s.stage = stage;
    s.module = modules.back()->handle();
    s.pName = "main";
    s.pSpecializationInfo = spec.values.empty() ? nullptr : &spec.info;
    stages.push_back(s);
    stage_names_.emplace_back(name);
    return static_cast<uint32_t>(stages.size() - 1);
  };
  auto general_group = [](uint32_t stage) {
    VkRayTracingShaderGroupCreateInfoKHR g{
        VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
    g.type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
    g.generalShader = stage;
    g.closestHitShader = g.anyHitShader = g.intersectionShader = VK_SHADER_UNUSED_KHR;
    return g;
  };
  std::vector<VkRayTracingShaderGroupCreateInfoKHR> groups;
  groups.push_back(general_group(add_stage(desc.raygen, VK_SHADER_STAGE_RAYGEN_BIT_KHR, "raygen")));
  for (size_t i = 0; i < desc.miss.size(); ++i) {
    groups.push_back(general_group(
        add_stage(desc.miss[i], VK_SHADER_STAGE_MISS_BIT_KHR, i == 0 ? "miss" : "shadow_miss")));
  }
  VkRayTracingShaderGroupCreateInfoKHR hit{VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
  hit.type = VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR;
  hit.generalShader = hit.anyHitShader = hit.intersectionShader = VK_SHADER_UNUSED_KHR;
  hit.closestHitShader =
      add_stage(desc.closest_hit, VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR, "closesthit");
  if (!desc.any_hit.empty()) {
    hit.anyHitShader = add_stage(desc.any_hit, VK_SHADER_STAGE_ANY_HIT_BIT_KHR, "anyhit");
  }
  groups.push_back(hit);

  VkRayTracingPipelineCreateInfoKHR ci{VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR};
  ci.stageCount = static_cast<uint32_t>(stages.size());
  ci.pStages = stages.data();
  ci.groupCount = static_cast<uint32_t>(groups.size());
  ci.pGroups = groups.data();
  ci.maxPipelineRayRecursionDepth = desc.max_recursion_depth;
  ci.layout = layout.handle();
  const PipelineCache* cache = ctx.pipeline_cache();
  VK_CHECK(ctx.rt().create_rt_pipelines(device_, VK_NULL_HANDLE,
                                        cache ? cache->handle() : VK_NULL_HANDLE, 1, &ci,
                                        nullptr, &pipeline_));
  if (cache) cache->save();
  try {
    build_sbt(ctx, static_cast<uint32_t>(groups.size()));
  } catch (...) {
    release();
    throw;
  }
}

void RayTracingPipeline::build_sbt(const Context& ctx, uint32_t group_count) {
  const auto& p = ctx.rt_props();
  const uint32_t stride = align_up(p.handle_size, p.handle_alignment);
  const uint32_t miss_count = group_count - 2;
  // Each region starts on shaderGroupBaseAlignment; raygen's size must equal its stride.
  const uint32_t raygen_size = align_up(stride, p.base_alignment);
  const uint32_t miss_size = align_up(stride * miss_count, p.base_alignment);
  const uint32_t hit_size = align_up(stride, p.base_alignment);
  std::vector<uint8_t> handles(size_t(group_count) * p.handle_size);
  VK_CHECK(ctx.rt().get_group_handles(device_, pipeline_, 0, group_count, handles.size(),
                                      handles.data()));
  sbt_ = Buffer(ctx, raygen_size + miss_size + hit_size + p.base_alignment,
                VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR |
                    VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
  const VkDeviceAddress base = (sbt_.address() + p.base_alignment - 1) /
                               p.base_alignment * p.base_alignment;
  const size_t base_offset = base - sbt_.address();
  auto put = [&](uint32_t group, size_t offset) {
    sbt_.upload(handles.data() + size_t(group) * p.handle_size, p.handle_size, base_offset + offset);
  };
  put(0, 0);
  for (uint32_t i = 0; i < miss_count; ++i) put(1 + i, raygen_size + size_t(i) * stride);
  put(group_count - 1, raygen_size + miss_size);
  raygen_ = {{base, stride, stride}, 1};
  miss_ = {{base + raygen_size, stride, stride * miss_count}, miss_count};
  hit_ = {{base + raygen_size + miss_size, stride, stride}, 1};
  callable_ = {};
}

RayTracingPipeline& RayTracingPipeline::operator=(RayTracingPipeline&& o) noexcept {
  if (this != &o) {
    release();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    pipeline_ = std::exchange(o.pipeline_, VK_NULL_HANDLE);
    sbt_ = std::move(o.sbt_);
    raygen_ = o.raygen_;
    miss_ = o.miss_;
    hit_ = o.hit_;
    callable_ = o.callable_;
    recursion_depth_ = o.recursion_depth_;
    stage_names_ = std::move(o.stage_names_);
  }
  return *this;
}

void RayTracingPipeline::release() {
  if (pipeline_) vkDestroyPipeline(device_, pipeline_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
}

ComputePipeline::ComputePipeline(const Context& ctx, const PipelineLayout& layout,
                                 const Spirv& code, const std::vector<uint32_t>& specialization)
    : device_(ctx.device()) {
  ShaderModule module(ctx, code);
  Specialization spec(specialization);
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module.handle();
  ci.stage.pName = "main";
  ci.stage.pSpecializationInfo = specialization.empty() ? nullptr : &spec.info;
  ci.layout = layout.handle();
  VK_CHECK(vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_));
}

ComputePipeline& ComputePipeline::operator=(ComputePipeline&& o) noexcept {
  if (this != &o) {
    release();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    pipeline_ = std::exchange(o.pipeline_, VK_NULL_HANDLE);
  }
  return *this;
}

void ComputePipeline::release() {
  if (pipeline_) vkDestroyPipeline(device_, pipeline_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
}

}  // namespace rhi
