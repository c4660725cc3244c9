// Error handling for Vulkan calls: every failure becomes a std::runtime_error naming the call.
#pragma once
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace rhi {

inline void vk_check(VkResult r, const char* what) {
  if (r != VK_SUCCESS) {
    throw std::runtime_error(std::string(what) + " failed with VkResult " + std::to_string(r));
  }
}

}  // namespace rhi

#define VK_CHECK(expr) ::rhi::vk_check((expr), #expr)
