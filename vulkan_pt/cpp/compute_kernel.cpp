#include "compute_kernel.h"

#include <stdexcept>

#include "rhi/resources.h"

namespace vpt {

namespace {

std::vector<rhi::Binding> storage_bindings(uint32_t n) {
  std::vector<rhi::Binding> b;
  for (uint32_t i = 0; i < n; ++i) b.push_back({i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER});
  return b;
}

}  // namespace

ComputeKernel::ComputeKernel(std::shared_ptr<rhi::Context> ctx, const rhi::Spirv& code,
                             uint32_t buffer_count, uint32_t push_constant_bytes,
                             const std::vector<uint32_t>& specialization)
    : ctx_(std::move(ctx)),
      buffer_count_(buffer_count),
      push_bytes_(push_constant_bytes),
      set_layout_(*ctx_, storage_bindings(buffer_count), VK_SHADER_STAGE_COMPUTE_BIT, true),
      layout_(*ctx_, {&set_layout_}, push_constant_bytes, VK_SHADER_STAGE_COMPUTE_BIT),
      pipeline_(*ctx_, layout_, code, specialization) {}

void ComputeKernel::run(std::vector<std::vector<uint8_t>*>& buffers, uint32_t gx, uint32_t gy,
                        uint32_t gz, const std::vector<uint8_t>& push_constants) {
  if (buffers.size() != buffer_count_) throw std::invalid_argument("wrong number of buffers");
  if (push_constants.size() != push_bytes_) {
    throw std::invalid_argument("push constants must be " + std::to_string(push_bytes_) +
                                " bytes");
  }
  std::vector<rhi::Buffer> gpu;
  for (auto* b : buffers) {
    gpu.emplace_back(*ctx_, b->size(),
                     VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
    gpu.back().upload(b->data(), b->size());
  }
  rhi::DescriptorWriter w;
  for (uint32_t i = 0; i < buffer_count_; ++i) {
    w.buffer(i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, gpu[i].handle());
  }
  auto writes = w.writes(VK_NULL_HANDLE);
  ctx_->submit_and_wait([&](VkCommandBuffer cmd) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.handle());
    ctx_->rt().cmd_push_descriptor_set(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_.handle(), 0,
                                       static_cast<uint32_t>(writes.size()), writes.data());
    if (push_bytes_) {
      vkCmdPushConstants(cmd, layout_.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_,
                         push_constants.data());
    }
    vkCmdDispatch(cmd, gx, gy, gz);
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0,
                         1, &mb, 0, nullptr, 0, nullptr);
  });
  for (uint32_t i = 0; i < buffer_count_; ++i) gpu[i].download(buffers[i]->data(), buffers[i]->size());
}

}  // namespace vpt
