// Descriptor set layouts, a pool with its sets, and write helpers.
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "rhi/context.h"

namespace rhi {

struct Binding {
  uint32_t binding;
  VkDescriptorType type;
  uint32_t count = 1;
  // A variable-count, partially bound array (bindless textures); must be the last binding.
  bool bindless = false;
};

class DescriptorSetLayout {
 public:
  DescriptorSetLayout() = default;
  DescriptorSetLayout(const Context& ctx, const std::vector<Binding>& bindings,
                      VkShaderStageFlags stages, bool push_descriptor);
  ~DescriptorSetLayout() { release(); }
  DescriptorSetLayout(DescriptorSetLayout&& o) noexcept { *this = std::move(o); }
  DescriptorSetLayout& operator=(DescriptorSetLayout&& o) noexcept;
  DescriptorSetLayout(const DescriptorSetLayout&) = delete;
  DescriptorSetLayout& operator=(const DescriptorSetLayout&) = delete;
  VkDescriptorSetLayout handle() const { return layout_; }
  const std::vector<Binding>& bindings() const { return bindings_; }

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout layout_ = VK_NULL_HANDLE;
  std::vector<Binding> bindings_;
};

// One pool sized for exactly the sets allocated from it (the non-push sets of one pipeline).
class DescriptorPool {
 public:
  DescriptorPool() = default;
  // variable_counts[i]: the count of set i's bindless binding (ignored if it has none).
  DescriptorPool(const Context& ctx, const std::vector<const DescriptorSetLayout*>& layouts,
                 const std::vector<uint32_t>& variable_counts);
  ~DescriptorPool() { release(); }
  DescriptorPool(DescriptorPool&& o) noexcept { *this = std::move(o); }
  DescriptorPool& operator=(DescriptorPool&& o) noexcept;
  DescriptorPool(const DescriptorPool&) = delete;
  DescriptorPool& operator=(const DescriptorPool&) = delete;
  const std::vector<VkDescriptorSet>& sets() const { return sets_; }

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> sets_;
};

// Collects descriptor writes; the info structs live as long as the writer. Used both for
// vkUpdateDescriptorSets and for vkCmdPushDescriptorSetKHR.
class DescriptorWriter {
 public:
  DescriptorWriter& buffer(uint32_t binding, VkDescriptorType type, VkBuffer buffer,
                           VkDeviceSize range = VK_WHOLE_SIZE);
  DescriptorWriter& storage_image(uint32_t binding, VkImageView view);
  DescriptorWriter& sampled_images(uint32_t binding, const std::vector<VkImageView>& views,
                                   const std::vector<VkSampler>& samplers);
  DescriptorWriter& acceleration_structure(uint32_t binding, VkAccelerationStructureKHR as);
  // Writes that target `set` (pass VK_NULL_HANDLE for push descriptors).
  std::vector<VkWriteDescriptorSet> writes(VkDescriptorSet set);
  void update(VkDevice device, VkDescriptorSet set);

 private:
  struct Pending {
    uint32_t binding;
    VkDescriptorType type;
    size_t first, count;  // into the info vector of its kind
    int kind;             // 0 buffer, 1 image, 2 acceleration structure
  };
  std::vector<Pending> pending_;
  std::vector<VkDescriptorBufferInfo> buffers_;
  std::vector<VkDescriptorImageInfo> images_;
  std::vector<VkAccelerationStructureKHR> accels_;
  std::vector<VkWriteDescriptorSetAccelerationStructureKHR> accel_infos_;
};

}  // namespace rhi
