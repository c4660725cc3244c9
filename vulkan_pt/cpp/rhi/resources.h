// Buffers, images and samplers: move-only RAII owners of a Vulkan handle and its memory.
#pragma once
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>

#include "rhi/context.h"

namespace rhi {

// A buffer in host-visible memory (device-local too where the device offers it), mapped for
// its whole life, with its device address when the usage asks for one.
class Buffer {
 public:
  Buffer() = default;
  Buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage);
  ~Buffer() { release(); }
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  VkDeviceAddress address() const { return address_; }
  void* mapped() const { return mapped_; }
  void upload(const void* data, size_t bytes, size_t offset = 0);
  void download(void* data, size_t bytes, size_t offset = 0) const;
  explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  VkDeviceAddress address_ = 0;
  void* mapped_ = nullptr;
};

// A 2D optimal-tiling image in device memory with one view, kept in VK_IMAGE_LAYOUT_GENERAL
// after creation (storage images and sampled textures alike).
class Image {
 public:
  Image() = default;
  Image(const Context& ctx, uint32_t width, uint32_t height, VkFormat format,
        VkImageUsageFlags usage);
  ~Image() { release(); }
  Image(Image&& o) noexcept { *this = std::move(o); }
  Image& operator=(Image&& o) noexcept;
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;

  VkImage handle() const { return image_; }
  VkImageView view() const { return view_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  VkFormat format() const { return format_; }

  // Copies tightly packed texels from/to host memory through a staging buffer.
  void upload(const Context& ctx, const void* data, size_t bytes);
  void download(const Context& ctx, void* data, size_t bytes) const;

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkImage image_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  uint32_t width_ = 0, height_ = 0;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
};

class Sampler {
 public:
  Sampler() = default;
  // Bilinear, LOD 0 only (Mitsuba does no mip-mapping), with glTF wrap modes per axis.
  Sampler(const Context& ctx, VkSamplerAddressMode wrap_u, VkSamplerAddressMode wrap_v);
  ~Sampler() { release(); }
  Sampler(Sampler&& o) noexcept { *this = std::move(o); }
  Sampler& operator=(Sampler&& o) noexcept;
  Sampler(const Sampler&) = delete;
  Sampler& operator=(const Sampler&) = delete;
  VkSampler handle() const { return sampler_; }

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkSampler sampler_ = VK_NULL_HANDLE;
};

size_t format_texel_size(VkFormat format);

}  // namespace rhi
