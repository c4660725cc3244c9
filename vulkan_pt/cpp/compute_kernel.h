// The kernel harness: a compute shader over storage buffers (set 0, bindings 0..n-1, push
// descriptors) with push constants, dispatched from Python on numpy arrays. Shader-level tests
// use it to call the very GLSL includes the path tracer compiles.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "rhi/context.h"
#include "rhi/descriptors.h"
#include "rhi/pipeline.h"

namespace vpt {

class ComputeKernel {
 public:
  ComputeKernel(std::shared_ptr<rhi::Context> ctx, const rhi::Spirv& code, uint32_t buffer_count,
                uint32_t push_constant_bytes, const std::vector<uint32_t>& specialization);
  // buffers[i] is uploaded to binding i and read back after the dispatch (in place).
  void run(std::vector<std::vector<uint8_t>*>& buffers, uint32_t groups_x, uint32_t groups_y,
           uint32_t groups_z, const std::vector<uint8_t>& push_constants);

 private:
  std::shared_ptr<rhi::Context> ctx_;
  uint32_t buffer_count_;
  uint32_t push_bytes_;
  rhi::DescriptorSetLayout set_layout_;
  rhi::PipelineLayout layout_;
  rhi::ComputePipeline pipeline_;
};

}  // namespace vpt
