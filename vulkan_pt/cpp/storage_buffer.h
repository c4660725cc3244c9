// Storage buffers of the scene and the pass: shader-readable, with a device address.
#pragma once
#include <cstddef>

#include "rhi/resources.h"

namespace vpt {

constexpr VkBufferUsageFlags kStorageUsage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;

// A buffer holding `bytes` of `data`; never empty (16 bytes for nothing), so that a binding the
// scene has nothing for still points at a valid buffer.
inline rhi::Buffer storage_buffer(const rhi::Context& ctx, const void* data, size_t bytes) {
  rhi::Buffer b(ctx, bytes > 0 ? bytes : 16, kStorageUsage);
  if (bytes) b.upload(data, bytes);
  return b;
}

}  // namespace vpt
