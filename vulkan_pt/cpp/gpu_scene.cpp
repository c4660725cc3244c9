#include "gpu_scene.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

#include "alias_table.h"
#include "device_layouts.h"
#include "morton.h"
#include "storage_buffer.h"

namespace vpt {

namespace {

using device::VERTEX_FLOATS;

VkSamplerAddressMode gltf_wrap(uint32_t mode) {
  switch (mode) {
    case 33071: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    case 33648: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
    default: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
  }
}

}  // namespace

GpuScene::GpuScene(std::shared_ptr<rhi::Context> ctx, PrimitiveOrder order)
    : ctx_(std::move(ctx)), order_(order) {
  // Placeholders so every binding is valid even when the scene has no environment.
  env_rgb_ = storage_buffer(*ctx_, nullptr, 0);
  env_alias_ = storage_buffer(*ctx_, nullptr, 0);
}

void GpuScene::require_not_built(const char* what) const {
  if (built_) throw std::logic_error(std::string(what) + " after build()");
}

uint32_t GpuScene::add_mesh(const float* vertices, uint32_t vertex_count, const uint32_t* indices,
                            uint32_t triangle_count, uint32_t material, bool opaque) {
  require_not_built("add_mesh");
  if (vertex_count == 0 || triangle_count == 0) throw std::invalid_argument("empty mesh");
  for (size_t i = 0; i < size_t(triangle_count) * 3; ++i) {
    if (indices[i] >= vertex_count) throw std::invalid_argument("mesh index out of range");
  }
  Mesh m;
  m.material = material;
  m.vertex_count = vertex_count;
  const auto t_order = std::chrono::steady_clock::now();
  std::vector<uint32_t> sorted(indices, indices + size_t(triangle_count) * 3);
  sort_triangles(vertices, VERTEX_FLOATS, sorted.data(), triangle_count, order_);
  order_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_order).count();
  const size_t vbytes = size_t(vertex_count) * VERTEX_FLOATS * sizeof(float);
  const VkBufferUsageFlags geom_usage =
      kStorageUsage | VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR;
  m.vertices = rhi::Buffer(*ctx_, vbytes, geom_usage);
  m.vertices.upload(vertices, vbytes);
  m.indices = rhi::Buffer(*ctx_, sorted.size() * sizeof(uint32_t), geom_usage);
  m.indices.upload(sorted.data(), sorted.size() * sizeof(uint32_t));
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (uint32_t i = 0; i < vertex_count; ++i) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(vertices[size_t(i) * VERTEX_FLOATS + a]));
      hi[a] = std::max(hi[a], double(vertices[size_t(i) * VERTEX_FLOATS + a]));
    }
  }
  for (int a = 0; a < 3; ++a) m.bounds_centre[a] = float(0.5 * (lo[a] + hi[a]));
  rhi::TriangleGeometry g;
  g.vertices = m.vertices.address();
  g.vertex_stride = VERTEX_FLOATS * sizeof(float);
  g.vertex_count = vertex_count;
  g.indices = m.indices.address();
  g.triangle_count = triangle_count;
  g.opaque = opaque;
  has_alpha_ = has_alpha_ || !opaque;
  auto t0 = std::chrono::steady_clock::now();
  m.blas = rhi::AccelerationStructure::build_blas(*ctx_, {g});
  blas_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  meshes_.push_back(std::move(m));
  return static_cast<uint32_t>(meshes_.size() - 1);
}

void GpuScene::add_instance(uint32_t mesh, const float* to_world_3x4) {
  require_not_built("add_instance");
  if (mesh >= meshes_.size()) throw std::out_of_range("instance of an unknown mesh");
  Instance r{mesh, {}};
  std::memcpy(r.to_world.data(), to_world_3x4, sizeof(float) * 12);
  instances_.push_back(r);
}

void GpuScene::set_materials(const void* data, size_t bytes) {
  require_not_built("set_materials");
  if (bytes % sizeof(device::Material) != 0) {
    throw std::invalid_argument("materials must be " + std::to_string(sizeof(device::Material)) +
                                "-byte Material records");
  }
  materials_ = storage_buffer(*ctx_, data, bytes);
  const auto* m = static_cast<const device::Material*>(data);
  for (size_t i = 0; i < bytes / sizeof(device::Material); ++i) {
    has_normal_textures_ = has_normal_textures_ || m[i].normal_tex >= 0;
    has_emissive_textures_ = has_emissive_textures_ || m[i].emissive_tex >= 0;
  }
}

uint32_t GpuScene::add_texture(const uint8_t* rgba8, const TextureDesc& d) {
  require_not_built("add_texture");
  rhi::Image img(*ctx_, d.width, d.height,
                 d.srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM,
                 VK_IMAGE_USAGE_SAMPLED_BIT);
  img.upload(*ctx_, rgba8, size_t(d.width) * d.height * 4);
  return push_texture(std::move(img), d);
}

uint32_t GpuScene::add_texture_f32(const float* rgba, const TextureDesc& d) {
  require_not_built("add_texture_f32");
  rhi::Image img(*ctx_, d.width, d.height, VK_FORMAT_R32G32B32A32_SFLOAT,
                 VK_IMAGE_USAGE_SAMPLED_BIT);
  img.upload(*ctx_, rgba, size_t(d.width) * d.height * 4 * sizeof(float));
  return push_texture(std::move(img), d);
}

uint32_t GpuScene::push_texture(rhi::Image img, const TextureDesc& d) {
  auto key = std::make_pair(d.wrap_s, d.wrap_t);
  auto it = sampler_cache_.find(key);
  if (it == sampler_cache_.end()) {
    samplers_.emplace_back(*ctx_, gltf_wrap(d.wrap_s), gltf_wrap(d.wrap_t));
    it = sampler_cache_.emplace(key, uint32_t(samplers_.size() - 1)).first;
  }
  texture_sampler_.push_back(it->second);
  textures_.push_back(std::move(img));
  return static_cast<uint32_t>(textures_.size() - 1);
}

void GpuScene::set_environment(const float* rgb, uint32_t width, uint32_t height,
                               const double* weights) {
  require_not_built("set_environment");
  const size_t n = size_t(width) * height;
  const auto t0 = std::chrono::steady_clock::now();
  const AliasTable t = build_alias_table(weights, n);
  alias_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<device::EnvAliasEntry> packed(n);
  for (size_t i = 0; i < n; ++i) packed[i] = {t.q[i], t.alias[i], t.pmf[i]};
  env_rgb_ = storage_buffer(*ctx_, rgb, n * 3 * sizeof(float));
  env_alias_ = storage_buffer(*ctx_, packed.data(), packed.size() * sizeof(packed[0]));
  env_width_ = width;
  env_height_ = height;
  env_weight_total_ = t.total;
  has_env_ = true;
}

void GpuScene::build() {
  require_not_built("build()");
  if (!materials_) throw std::logic_error("set_materials before build()");
  // TLAS instances in the scene's order of their bounds' centres; the custom index keeps the
  // original instance index so that shading data stays addressable.
  std::vector<float> centres;
  for (const auto& inst : instances_) {
    const auto& m = meshes_[inst.mesh];
    const auto& t = inst.to_world;
    for (int r = 0; r < 3; ++r) {
      centres.push_back(t[r * 4 + 0] * m.bounds_centre[0] + t[r * 4 + 1] * m.bounds_centre[1] +
                        t[r * 4 + 2] * m.bounds_centre[2] + t[r * 4 + 3]);
    }
  }
  const auto order = order_ == PrimitiveOrder::MedianSplit
                         ? median_split_order(centres.data(), instances_.size())
                         : morton_order(centres.data(), instances_.size());
  std::vector<VkAccelerationStructureInstanceKHR> vk_instances;
  for (uint32_t k : order) {
    const auto& inst = instances_[k];
    VkAccelerationStructureInstanceKHR vi{};
    std::memcpy(&vi.transform, inst.to_world.data(), sizeof(float) * 12);
    vi.instanceCustomIndex = k;
    vi.mask = 0xFF;
    vi.instanceShaderBindingTableRecordOffset = 0;
    vi.accelerationStructureReference = meshes_[inst.mesh].blas.address();
    vk_instances.push_back(vi);
  }
  std::vector<device::InstanceInfo> infos;
  for (const auto& inst : instances_) {
    infos.push_back({inst.mesh, 0, 0, 0});
    triangles_ += meshes_[inst.mesh].indices.size() / (3 * sizeof(uint32_t));
  }
  // An empty scene still gets a valid (empty) TLAS: the spec allows zero instances.
  tlas_ = rhi::AccelerationStructure::build_tlas(*ctx_, vk_instances);
  instance_info_ = storage_buffer(*ctx_, infos.data(), infos.size() * sizeof(infos[0]));
  std::vector<device::GeometryInfo> geoms;
  for (const auto& m : meshes_) {
    geoms.push_back(
        {m.vertices.address(), m.indices.address(), m.material, m.vertex_count, 0, 0});
  }
  geometry_info_ = storage_buffer(*ctx_, geoms.data(), geoms.size() * sizeof(geoms[0]));
  built_ = true;
}

std::vector<VkImageView> GpuScene::texture_views() const {
  std::vector<VkImageView> views;
  for (const auto& t : textures_) views.push_back(t.view());
  return views;
}

std::vector<VkSampler> GpuScene::texture_samplers() const {
  std::vector<VkSampler> out;
  for (uint32_t s : texture_sampler_) out.push_back(samplers_[s].handle());
  return out;
}

}  // namespace vpt
