#include "rhi/descriptors.h"

#include <map>
#include <utility>

#include "rhi/check.h"

namespace rhi {

DescriptorSetLayout::DescriptorSetLayout(const Context& ctx, const std::vector<Binding>& bindings,
                                         VkShaderStageFlags stages, bool push_descriptor)
    : device_(ctx.device()), bindings_(bindings) {
  std::vector<VkDescriptorSetLayoutBinding> vk;
  std::vector<VkDescriptorBindingFlags> flags;
  bool any_bindless = false;
  for (const auto& b : bindings) {
    VkDescriptorSetLayoutBinding lb{};
    lb.binding = b.binding;
    lb.descriptorType = b.type;
    lb.descriptorCount = b.count;
    lb.stageFlags = stages;
    vk.push_back(lb);
    flags.push_back(b.bindless ? VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT |
                                     VK_DESCRIPTOR_BINDING_VARIABLE_DESCRIPTOR_COUNT_BIT
                               : 0);
    any_bindless = any_bindless || b.bindless;
  }
  VkDescriptorSetLayoutBindingFlagsCreateInfo fci{
      VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_BINDING_FLAGS_CREATE_INFO};
  fci.bindingCount = static_cast<uint32_t>(flags.size());
  fci.pBindingFlags = flags.data();
  VkDescriptorSetLayoutCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  ci.bindingCount = static_cast<uint32_t>(vk.size());
  ci.pBindings = vk.data();
  if (push_descriptor) ci.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
  if (any_bindless) ci.pNext = &fci;
  VK_CHECK(vkCreateDescriptorSetLayout(device_, &ci, nullptr, &layout_));
}

DescriptorSetLayout& DescriptorSetLayout::operator=(DescriptorSetLayout&& o) noexcept {
  if (this != &o) {
    release();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    layout_ = std::exchange(o.layout_, VK_NULL_HANDLE);
    bindings_ = std::move(o.bindings_);
  }
  return *this;
}

void DescriptorSetLayout::release() {
  if (layout_) vkDestroyDescriptorSetLayout(device_, layout_, nullptr);
  layout_ = VK_NULL_HANDLE;
}

DescriptorPool::DescriptorPool(const Context& ctx,
                               const std::vector<const DescriptorSetLayout*>& layouts,
                               const std::vector<uint32_t>& variable_counts)
    : device_(ctx.device()) {
  std::map<VkDescriptorType, uint32_t> totals;
  for (size_t i = 0; i < layouts.size(); ++i) {
    for (const auto& b : layouts[i]->bindings()) {
      totals[b.type] += b.bindless ? std::max(1u, variable_counts[i]) : b.count;
    }
  }
  std::vector<VkDescriptorPoolSize> sizes;
  for (auto [type, n] : totals) sizes.push_back({type, n});
  VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pci.maxSets = static_cast<uint32_t>(layouts.size());
  pci.poolSizeCount = static_cast<uint32_t>(sizes.size());
  pci.pPoolSizes = sizes.data();
  VK_CHECK(vkCreateDescriptorPool(device_, &pci, nullptr, &pool_));

  std::vector<VkDescriptorSetLayout> handles;
  for (auto* l : layouts) handles.push_back(l->handle());
  VkDescriptorSetVariableDescriptorCountAllocateInfo vci{
      VK_STRUCTURE_TYPE_DESCRIPTOR_SET_VARIABLE_DESCRIPTOR_COUNT_ALLOCATE_INFO};
  vci.descriptorSetCount = static_cast<uint32_t>(variable_counts.size());
  vci.pDescriptorCounts = variable_counts.data();
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pool_;
  ai.descriptorSetCount = static_cast<uint32_t>(handles.size());
  ai.pSetLayouts = handles.data();
  ai.pNext = &vci;
  sets_.resize(handles.size());
  VK_CHECK(vkAllocateDescriptorSets(device_, &ai, sets_.data()));
}

DescriptorPool& DescriptorPool::operator=(DescriptorPool&& o) noexcept {
  if (this != &o) {
    release();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    pool_ = std::exchange(o.pool_, VK_NULL_HANDLE);
    sets_ = std::move(o.sets_);
  }
  return *this;
}

void DescriptorPool::release() {
  if (pool_) vkDestroyDescriptorPool(device_, pool_, nullptr);  // frees its sets
  pool_ = VK_NULL_HANDLE;
  sets_.clear();
}

DescriptorWriter& DescriptorWriter::buffer(uint32_t binding, VkDescriptorType type,
                                           VkBuffer buffer, VkDeviceSize range) {
  pending_.push_back({binding, type, buffers_.size(), 1, 0});
  buffers_.push_back({buffer, 0, range});
  return *this;
}

DescriptorWriter& DescriptorWriter::storage_image(uint32_t binding, VkImageView view) {
  pending_.push_back({binding, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, images_.size(), 1, 1});
  images_.push_back({VK_NULL_HANDLE, view, VK_IMAGE_LAYOUT_GENERAL});
  return *this;
}

DescriptorWriter& DescriptorWriter::sampled_images(uint32_t binding,
                                                   const std::vector<VkImageView>& views,
                                                   const std::vector<VkSampler>& samplers) {
  if (views.empty()) return *this;
  pending_.push_back(
      {binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, images_.size(), views.size(), 1});
  for (size_t i = 0; i < views.size(); ++i) {
    images_.push_back({samplers[i], views[i], VK_IMAGE_LAYOUT_GENERAL});
  }
  return *this;
}

DescriptorWriter& DescriptorWriter::acceleration_structure(uint32_t binding,
                                                           VkAccelerationStructureKHR as) {
  pending_.push_back(
      {binding, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, accels_.size(), 1, 2});
  accels_.push_back(as);
  return *this;
}

std::vector<VkWriteDescriptorSet> DescriptorWriter::writes(VkDescriptorSet set) {
  // The pointers below refer into vectors that no longer grow.
  accel_infos_.clear();
  accel_infos_.reserve(pending_.size());
  std::vector<VkWriteDescriptorSet> out;
  for (const auto& p : pending_) {
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set;
    w.dstBinding = p.binding;
    w.descriptorType = p.type;
    w.descriptorCount = static_cast<uint32_t>(p.count);
    if (p.kind == 0) w.pBufferInfo = &buffers_[p.first];
    if (p.kind == 1) w.pImageInfo = &images_[p.first];
    if (p.kind == 2) {
      VkWriteDescriptorSetAccelerationStructureKHR a{
          VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR};
      a.accelerationStructureCount = 1;
      a.pAccelerationStructures = &accels_[p.first];
      accel_infos_.push_back(a);
      w.pNext = &accel_infos_.back();
    }
    out.push_back(w);
  }
  return out;
}

void DescriptorWriter::update(VkDevice device, VkDescriptorSet set) {
  auto w = writes(set);
  vkUpdateDescriptorSets(device, static_cast<uint32_t>(w.size()), w.data(), 0, nullptr);
}

}  // namespace rhi
