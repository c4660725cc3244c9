// Bottom- and top-level acceleration structures, built on the device queue (lavapipe has no
// host-side builds). The caller orders primitives: lavapipe's builder keeps submission order.
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "rhi/context.h"
#include "rhi/resources.h"

namespace rhi {

struct TriangleGeometry {
  VkDeviceAddress vertices = 0;  // float3 positions at the start of each vertex
  VkDeviceSize vertex_stride = 0;
  uint32_t vertex_count = 0;
  VkDeviceAddress indices = 0;  // uint32 triplets
  uint32_t triangle_count = 0;
  bool opaque = true;  // VK_GEOMETRY_OPAQUE_BIT_KHR: such geometry never reaches the any-hit
};

class AccelerationStructure {
 public:
  AccelerationStructure() = default;
  ~AccelerationStructure() { release(); }
  AccelerationStructure(AccelerationStructure&& o) noexcept { *this = std::move(o); }
  AccelerationStructure& operator=(AccelerationStructure&& o) noexcept;
  AccelerationStructure(const AccelerationStructure&) = delete;
  AccelerationStructure& operator=(const AccelerationStructure&) = delete;

  static AccelerationStructure build_blas(const Context& ctx,
                                          const std::vector<TriangleGeometry>& geometries);
  // instances: VkAccelerationStructureInstanceKHR records.
  static AccelerationStructure build_tlas(
      const Context& ctx, const std::vector<VkAccelerationStructureInstanceKHR>& instances);

  VkAccelerationStructureKHR handle() const { return as_; }
  VkDeviceAddress address() const { return address_; }
  VkDeviceSize size() const { return storage_.size(); }

 private:
  void release();
  static AccelerationStructure build(const Context& ctx, VkAccelerationStructureTypeKHR type,
                                     const std::vector<VkAccelerationStructureGeometryKHR>& geoms,
                                     const std::vector<uint32_t>& primitive_counts);
  const Context* ctx_ = nullptr;
  Buffer storage_;
  VkAccelerationStructureKHR as_ = VK_NULL_HANDLE;
  VkDeviceAddress address_ = 0;
};

}  // namespace rhi
