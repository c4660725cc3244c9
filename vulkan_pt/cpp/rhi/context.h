// Instance, device choice, queue, command submission and the ray-tracing entry points.
// lavapipe's loader exports no extension commands, so every KHR command is fetched with
// vkGetDeviceProcAddr into RtFunctions.
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pipeline_cache.h"

namespace rhi {

struct RtFunctions {
  PFN_vkCreateAccelerationStructureKHR create_as = nullptr;
  PFN_vkDestroyAccelerationStructureKHR destroy_as = nullptr;
  PFN_vkGetAccelerationStructureBuildSizesKHR get_as_build_sizes = nullptr;
  PFN_vkCmdBuildAccelerationStructuresKHR cmd_build_as = nullptr;
  PFN_vkGetAccelerationStructureDeviceAddressKHR get_as_address = nullptr;
  PFN_vkCreateRayTracingPipelinesKHR create_rt_pipelines = nullptr;
  PFN_vkGetRayTracingShaderGroupHandlesKHR get_group_handles = nullptr;
  PFN_vkCmdTraceRaysKHR cmd_trace_rays = nullptr;
  PFN_vkCmdPushDescriptorSetKHR cmd_push_descriptor_set = nullptr;
};

struct RtProperties {
  uint32_t handle_size = 0;
  uint32_t handle_alignment = 0;
  uint32_t base_alignment = 0;
  uint32_t max_recursion_depth = 0;
  uint32_t min_scratch_alignment = 0;
};

// Messages the validation layer reported, counted by severity; the tests assert zero errors.
struct ValidationLog {
  uint32_t errors = 0;
  uint32_t warnings = 0;
  std::vector<std::string> messages;
};

class Context {
 public:
  // device: "lavapipe" (CPU, the default) or "gpu" (the first discrete GPU, else integrated).
  Context(const std::string& device, bool validation);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  const RtFunctions& rt() const { return rt_; }
  const RtProperties& rt_props() const { return rt_props_; }
  const std::string& device_name() const { return device_name_; }
  const std::string& driver_name() const { return driver_name_; }
  bool is_cpu() const { return is_cpu_; }
  const ValidationLog& validation_log() const { return log_; }
  bool validation_enabled() const { return debug_messenger_ != VK_NULL_HANDLE; }

  uint32_t find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags want) const;

  // Pipelines are created through a cache kept in `path` (a file; created when missing).
  void use_pipeline_cache(const std::string& path);
  const PipelineCache* pipeline_cache() const { return pipeline_cache_.get(); }

  // Records with `record` into a fresh primary command buffer, submits it and waits.
  void submit_and_wait(const std::function<void(VkCommandBuffer)>& record) const;

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(
      VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

  void release();
  void pick_physical_device(const std::string& device);
  void create_device();

  std::unique_ptr<PipelineCache> pipeline_cache_;  // destroyed before the device (release())
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT debug_messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  RtFunctions rt_{};
  RtProperties rt_props_{};
  VkPhysicalDeviceMemoryProperties memory_props_{};
  std::string device_name_;
  std::string driver_name_;
  bool is_cpu_ = false;
  ValidationLog log_;
};

}  // namespace rhi
