#include "rhi/context.h"

#include <cstring>
#include <stdexcept>

#include "rhi/check.h"

namespace rhi {

namespace {

const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool has_layer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers) {
    if (std::strcmp(l.layerName, name) == 0) return true;
  }
  return false;
}

bool has_device_extensions(VkPhysicalDevice pd, const std::vector<const char*>& wanted) {
  uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, exts.data());
  for (const char* w : wanted) {
    bool found = false;
    for (const auto& e : exts) found = found || std::strcmp(e.extensionName, w) == 0;
    if (!found) return false;
  }
  return true;
}

const std::vector<const char*> kDeviceExtensions = {
    VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME,
    VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME,
    // Required by acceleration_structure; lavapipe accepts its absence, the validation layer not.
    VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME,
    VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME,
};

template <typename T>
T load_device_fn(VkDevice device, const char* name) {
  auto fn = reinterpret_cast<T>(vkGetDeviceProcAddr(device, name));
  if (!fn) throw std::runtime_error(std::string("vkGetDeviceProcAddr found no ") + name);
  return fn;
}

}  // namespace

VKAPI_ATTR VkBool32 VKAPI_CALL Context::debug_callback(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* log = static_cast<ValidationLog*>(user);
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    ++log->errors;
  } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    ++log->warnings;
  } else {
    return VK_FALSE;
  }
  if (log->messages.size() < 256) log->messages.emplace_back(data->pMessage);
  return VK_FALSE;
}

Context::Context(const std::string& device, bool validation) {
  if (validation && !has_layer(kValidationLayer)) {
    throw std::runtime_error("validation requested but VK_LAYER_KHRONOS_validation is not installed");
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "vulkan_pt";
  app.apiVersion = VK_API_VERSION_1_3;
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (validation) {
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = &Context::debug_callback;
  dbg.pUserData = &log_;

  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  ici.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  ici.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  if (validation) ici.pNext = &dbg;  // also catches messages from vkCreateInstance itself
  VK_CHECK(vkCreateInstance(&ici, nullptr, &instance_));
  try {
    if (validation) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      VK_CHECK(create(instance_, &dbg, nullptr, &debug_messenger_));
    }
    pick_physical_device(device);
    create_device();
  } catch (...) {
    release();  // a throwing constructor runs no destructor
    throw;
  }
}

Context::~Context() { release(); }

void Context::use_pipeline_cache(const std::string& path) {
  pipeline_cache_.reset();
  pipeline_cache_ = std::make_unique<PipelineCache>(device_, path);
}

void Context::release() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    pipeline_cache_.reset();
    if (fence_) vkDestroyFence(device_, fence_, nullptr);
    if (command_pool_) vkDestroyCommandPool(device_, command_pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (debug_messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    destroy(instance_, debug_messenger_, nullptr);
    debug_messenger_ = VK_NULL_HANDLE;
  }
  if (instance_) {
    vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
  }
}

void Context::pick_physical_device(const std::string& device) {
  if (device != "lavapipe" && device != "gpu") {
    throw std::invalid_argument("device must be 'lavapipe' or 'gpu', got '" + device + "'");
  }
  uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance_, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vkEnumeratePhysicalDevices(instance_, &n, devices.data());
  VkPhysicalDevice best = VK_NULL_HANDLE;
  int best_score = -1;
  for (auto pd : devices) {
    if (!has_device_extensions(pd, kDeviceExtensions)) continue;
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(pd, &p);
    int score = -1;
    if (device == "lavapipe") {
      score = p.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? 1 : -1;
    } else if (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU) {
      score = 3;
    } else if (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU) {
      score = 2;
    }
    if (score > best_score) {
      best = pd;
      best_score = score;
    }
  }
  if (best == VK_NULL_HANDLE) {
    throw std::runtime_error(
        device == "lavapipe"
            ? "no lavapipe device with VK_KHR_ray_tracing_pipeline (install Mesa >= 25 from "
              "bookworm-backports: make setup)"
            : "no GPU with VK_KHR_ray_tracing_pipeline and VK_KHR_acceleration_structure found");
  }
  physical_ = best;
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceRayTracingPipelinePropertiesKHR rtp{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_PROPERTIES_KHR};
  VkPhysicalDeviceAccelerationStructurePropertiesKHR asp{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_PROPERTIES_KHR};
  rtp.pNext = &asp;
  driver.pNext = &rtp;
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &driver;
  vkGetPhysicalDeviceProperties2(physical_, &props);
  device_name_ = props.properties.deviceName;
  driver_name_ = std::string(driver.driverName) + " " + driver.driverInfo;
  is_cpu_ = props.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  rt_props_.handle_size = rtp.shaderGroupHandleSize;
  rt_props_.handle_alignment = rtp.shaderGroupHandleAlignment;
  rt_props_.base_alignment = rtp.shaderGroupBaseAlignment;
  rt_props_.max_recursion_depth = rtp.maxRayRecursionDepth;
  rt_props_.min_scratch_alignment = asp.minAccelerationStructureScratchOffsetAlignment;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_props_);
}

void Context::create_device() {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical_, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(physical_, &n, families.data());
  bool found = false;
  for (uint32_t i = 0; i < n && !found; ++i) {
    if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
      queue_family_ = i;
      found = true;
    }
  }
  if (!found) throw std::runtime_error("no compute queue family");

  // Feature chain as measured on lavapipe: 1.2 and 1.3 core structs plus the two KHR structs;
  // the promoted per-feature structs must not be chained as well.
  VkPhysicalDeviceRayTracingPipelineFeaturesKHR rtf{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
  rtf.rayTracingPipeline = VK_TRUE;
  VkPhysicalDeviceAccelerationStructureFeaturesKHR asf{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR};
  asf.accelerationStructure = VK_TRUE;
  asf.pNext = &rtf;
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  f13.synchronization2 = VK_TRUE;
  f13.pNext = &asf;
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  f12.bufferDeviceAddress = VK_TRUE;
  f12.descriptorIndexing = VK_TRUE;
  f12.runtimeDescriptorArray = VK_TRUE;
  f12.descriptorBindingPartiallyBound = VK_TRUE;
  f12.descriptorBindingVariableDescriptorCount = VK_TRUE;
  f12.shaderSampledImageArrayNonUniformIndexing = VK_TRUE;
  f12.shaderStorageBufferArrayNonUniformIndexing = VK_TRUE;
  f12.pNext = &f13;
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  f2.features.shaderInt64 = VK_TRUE;
  f2.pNext = &f12;

  float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = queue_family_;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.pNext = &f2;
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = static_cast<uint32_t>(kDeviceExtensions.size());
  dci.ppEnabledExtensionNames = kDeviceExtensions.data();
  VK_CHECK(vkCreateDevice(physical_, &dci, nullptr, &device_));
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

  rt_.create_as = load_device_fn<PFN_vkCreateAccelerationStructureKHR>(
      device_, "vkCreateAccelerationStructureKHR");
  rt_.destroy_as = load_device_fn<PFN_vkDestroyAccelerationStructureKHR>(
      device_, "vkDestroyAccelerationStructureKHR");
  rt_.get_as_build_sizes = load_device_fn<PFN_vkGetAccelerationStructureBuildSizesKHR>(
      device_, "vkGetAccelerationStructureBuildSizesKHR");
  rt_.cmd_build_as = load_device_fn<PFN_vkCmdBuildAccelerationStructuresKHR>(
      device_, "vkCmdBuildAccelerationStructuresKHR");
  rt_.get_as_address = load_device_fn<PFN_vkGetAccelerationStructureDeviceAddressKHR>(
      device_, "vkGetAccelerationStructureDeviceAddressKHR");
  rt_.create_rt_pipelines = load_device_fn<PFN_vkCreateRayTracingPipelinesKHR>(
      device_, "vkCreateRayTracingPipelinesKHR");
  rt_.get_group_handles = load_device_fn<PFN_vkGetRayTracingShaderGroupHandlesKHR>(
      device_, "vkGetRayTracingShaderGroupHandlesKHR");
  rt_.cmd_trace_rays = load_device_fn<PFN_vkCmdTraceRaysKHR>(device_, "vkCmdTraceRaysKHR");
  rt_.cmd_push_descriptor_set =
      load_device_fn<PFN_vkCmdPushDescriptorSetKHR>(device_, "vkCmdPushDescriptorSetKHR");

  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = queue_family_;
  VK_CHECK(vkCreateCommandPool(device_, &pci, nullptr, &command_pool_));
  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VK_CHECK(vkCreateFence(device_, &fci, nullptr, &fence_));
}

uint32_t Context::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags want) const {
  for (uint32_t i = 0; i < memory_props_.memoryTypeCount; ++i) {
    if ((type_bits & (1u << i)) &&
        (memory_props_.memoryTypes[i].propertyFlags & want) == want) {
      return i;
    }
  }
  return UINT32_MAX;
}

void Context::submit_and_wait(const std::function<void(VkCommandBuffer)>& record) const {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = command_pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateCommandBuffers(device_, &ai, &cmd));
  struct Free {  // frees the command buffer on every exit path
    VkDevice d;
    VkCommandPool p;
    VkCommandBuffer c;
    ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
  } guard{device_, command_pool_, cmd};
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
  record(cmd);
  VK_CHECK(vkEndCommandBuffer(cmd));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  VK_CHECK(vkResetFences(device_, 1, &fence_));
  VK_CHECK(vkQueueSubmit(queue_, 1, &si, fence_));
  VK_CHECK(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
}

}  // namespace rhi
