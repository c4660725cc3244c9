#include "rhi/accel.h"

#include <stdexcept>
#include <utility>

#include "rhi/check.h"

namespace rhi {

namespace {

VkDeviceSize align_up(VkDeviceSize v, VkDeviceSize a) { return a ? (v + a - 1) / a * a : v; }

}  // namespace

AccelerationStructure& AccelerationStructure::operator=(AccelerationStructure&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    storage_ = std::move(o.storage_);
    as_ = std::exchange(o.as_, VK_NULL_HANDLE);
    address_ = std::exchange(o.address_, 0);
  }
  return *this;
}

void AccelerationStructure::release() {
  if (as_) ctx_->rt().destroy_as(ctx_->device(), as_, nullptr);
  as_ = VK_NULL_HANDLE;
}

AccelerationStructure AccelerationStructure::build(
    const Context& ctx, VkAccelerationStructureTypeKHR type,
    const std::vector<VkAccelerationStructureGeometryKHR>& geoms,
    const std::vector<uint32_t>& primitive_counts) {
  VkAccelerationStructureBuildGeometryInfoKHR info{
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
  info.type = type;
  info.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
  info.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
  info.geometryCount = static_cast<uint32_t>(geoms.size());
  info.pGeometries = geoms.data();
  VkAccelerationStructureBuildSizesInfoKHR sizes{
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR};
  ctx.rt().get_as_build_sizes(ctx.device(), VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &info,
                              primitive_counts.data(), &sizes);

  AccelerationStructure out;
  out.ctx_ = &ctx;
  out.storage_ = Buffer(ctx, sizes.accelerationStructureSize,
                        VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR |
                            VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
  VkAccelerationStructureCreateInfoKHR ci{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_CREATE_INFO_KHR};
  ci.buffer = out.storage_.handle();
  ci.size = sizes.accelerationStructureSize;
  ci.type = type;
  VK_CHECK(ctx.rt().create_as(ctx.device(), &ci, nullptr, &out.as_));

  // Scratch must be aligned to minAccelerationStructureScratchOffsetAlignment: over-allocate.
  const VkDeviceSize align = ctx.rt_props().min_scratch_alignment;
  Buffer scratch(ctx, sizes.buildScratchSize + align,
                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
  info.dstAccelerationStructure = out.as_;
  info.scratchData.deviceAddress = align_up(scratch.address(), align);

  std::vector<VkAccelerationStructureBuildRangeInfoKHR> ranges(primitive_counts.size());
  for (size_t i = 0; i < ranges.size(); ++i) ranges[i].primitiveCount = primitive_counts[i];
  const VkAccelerationStructureBuildRangeInfoKHR* range_ptr = ranges.data();
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    ctx.rt().cmd_build_as(cmd, 1, &info, &range_ptr);
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR;
    mb.dstAccessMask = VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                         VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  });

  VkAccelerationStructureDeviceAddressInfoKHR ai{
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_DEVICE_ADDRESS_INFO_KHR};
  ai.accelerationStructure = out.as_;
  out.address_ = ctx.rt().get_as_address(ctx.device(), &ai);
  return out;
}

AccelerationStructure AccelerationStructure::build_blas(
    const Context& ctx, const std::vector<TriangleGeometry>& geometries) {
  std::vector<VkAccelerationStructureGeometryKHR> geoms;
  std::vector<uint32_t> counts;
  for (const auto& g : geometries) {
    VkAccelerationStructureGeometryKHR geom{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
    geom.geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
    geom.flags = g.opaque ? VK_GEOMETRY_OPAQUE_BIT_KHR
                          : VK_GEOMETRY_NO_DUPLICATE_ANY_HIT_INVOCATION_BIT_KHR;
    auto& tri = geom.geometry.triangles;
    tri.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR;
    tri.vertexFormat = VK_FORMAT_R32G32B32_SFLOAT;
    tri.vertexData.deviceAddress = g.vertices;
    tri.vertexStride = g.vertex_stride;
    tri.maxVertex = g.vertex_count > 0 ? g.vertex_count - 1 : 0;
    tri.indexType = VK_INDEX_TYPE_UINT32;
    tri.indexData.deviceAddress = g.indices;
    geoms.push_back(geom);
    counts.push_back(g.triangle_count);
  }
  return build(ctx, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, geoms, counts);
}

AccelerationStructure AccelerationStructure::build_tlas(
    const Context& ctx, const std::vector<VkAccelerationStructureInstanceKHR>& instances) {
  Buffer instance_buffer(ctx, sizeof(VkAccelerationStructureInstanceKHR) * instances.size(),
                         VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR |
                             VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
  instance_buffer.upload(instances.data(),
                         sizeof(VkAccelerationStructureInstanceKHR) * instances.size());
  VkAccelerationStructureGeometryKHR geom{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
  geom.geometryType = VK_GEOMETRY_TYPE_INSTANCES_KHR;
  geom.geometry.instances.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_INSTANCES_DATA_KHR;
  geom.geometry.instances.data.deviceAddress = instance_buffer.address();
  return build(ctx, VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR, {geom},
               {static_cast<uint32_t>(instances.size())});
}

}  // namespace rhi
