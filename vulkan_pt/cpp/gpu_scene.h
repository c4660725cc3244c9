// GpuScene: the scene's GPU resources, uploaded once and then only read: per-mesh vertex/index
// buffers with their BLAS, the TLAS over the instances, bindless textures with their samplers,
// the material, instance and geometry records, and the environment map with its alias table.
// Knows nothing of glTF (the Python side hands it flat arrays) nor of the pass that binds it.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "morton.h"
#include "rhi/accel.h"
#include "rhi/context.h"
#include "rhi/resources.h"

namespace vpt {

struct TextureDesc {
  uint32_t width = 0, height = 0;
  bool srgb = false;
  uint32_t wrap_s = 10497, wrap_t = 10497;  // glTF sampler enums
};

class GpuScene {
 public:
  // `order`: how triangles and instances are submitted to the builder (the tree lavapipe makes).
  explicit GpuScene(std::shared_ptr<rhi::Context> ctx,
                    PrimitiveOrder order = PrimitiveOrder::MedianSplit);

  // ---- uploads (before build()) ----
  // vertices: n x VERTEX_FLOATS floats (host_device.h); indices: m x 3. Returns the mesh id.
  uint32_t add_mesh(const float* vertices, uint32_t vertex_count, const uint32_t* indices,
                    uint32_t triangle_count, uint32_t material, bool opaque);
  // to_world: 3 x 4 row-major (VkTransformMatrixKHR).
  void add_instance(uint32_t mesh, const float* to_world_3x4);
  void set_materials(const void* data, size_t bytes);  // device::Material records
  uint32_t add_texture(const uint8_t* rgba8, const TextureDesc& desc);
  // Linear float texels (height x width x 4): colour textures the host decoded from sRGB.
  // lavapipe's own sRGB decode is up to 0.34 % off (byte 128: 0.2166 for 0.21586), which the
  // image battery sees on a directly seen textured emitter; float32 filtering is exact enough.
  uint32_t add_texture_f32(const float* rgba, const TextureDesc& desc);
  // rgb: height x width x 3 floats, row 0 = +Y. weights: one non-negative weight per sampling
  // cell (row-major, as gpu_scene.env_sampling_weights); the alias table is built from them
  // here and stays here. All-zero weights leave env NEE impossible.
  void set_environment(const float* rgb, uint32_t width, uint32_t height,
                       const double* weights);
  void build();  // TLAS, instance and geometry records; once, after the uploads

  // ---- what the pass binds and specialises on ----
  bool built() const { return built_; }
  const rhi::Context& context() const { return *ctx_; }
  std::shared_ptr<rhi::Context> shared_context() const { return ctx_; }
  VkAccelerationStructureKHR tlas() const { return tlas_.handle(); }
  VkBuffer materials() const { return materials_.handle(); }
  VkBuffer instance_info() const { return instance_info_.handle(); }
  VkBuffer geometry_info() const { return geometry_info_.handle(); }
  VkBuffer env_alias() const { return env_alias_.handle(); }
  VkBuffer env_radiance() const { return env_rgb_.handle(); }
  std::vector<VkImageView> texture_views() const;
  std::vector<VkSampler> texture_samplers() const;  // one per texture, shared where equal
  uint32_t texture_count() const { return static_cast<uint32_t>(textures_.size()); }
  bool has_alpha() const { return has_alpha_; }  // any MASK / BLEND geometry
  bool has_normal_textures() const { return has_normal_textures_; }  // any material's
  bool has_emissive_textures() const { return has_emissive_textures_; }
  bool has_env() const { return has_env_; }
  bool env_nee_possible() const { return env_weight_total_ > 0.0; }
  double env_weight_total() const { return env_weight_total_; }
  uint32_t env_width() const { return env_width_; }
  uint32_t env_height() const { return env_height_; }

  // ---- introspection ----
  double blas_build_seconds() const { return blas_seconds_; }
  double blas_order_seconds() const { return order_seconds_; }  // host-side triangle sort
  double alias_build_seconds() const { return alias_seconds_; }  // the env alias table (host)
  uint64_t triangle_count() const { return triangles_; }  // instanced

 private:
  struct Mesh {
    rhi::Buffer vertices, indices;
    rhi::AccelerationStructure blas;
    uint32_t material = 0;
    uint32_t vertex_count = 0;
    float bounds_centre[3] = {0, 0, 0};
  };
  struct Instance {
    uint32_t mesh;
    std::array<float, 12> to_world;
  };

  void require_not_built(const char* what) const;
  uint32_t push_texture(rhi::Image image, const TextureDesc& desc);  // sampler + bookkeeping

  std::shared_ptr<rhi::Context> ctx_;
  PrimitiveOrder order_;
  bool built_ = false;
  bool has_alpha_ = false;
  bool has_normal_textures_ = false;
  bool has_emissive_textures_ = false;
  bool has_env_ = false;
  double env_weight_total_ = 0.0;
  uint32_t env_width_ = 0, env_height_ = 0;
  uint64_t triangles_ = 0;
  double blas_seconds_ = 0.0;
  double order_seconds_ = 0.0;
  double alias_seconds_ = 0.0;

  std::vector<Mesh> meshes_;
  std::vector<Instance> instances_;
  std::vector<rhi::Image> textures_;
  std::vector<rhi::Sampler> samplers_;
  std::vector<uint32_t> texture_sampler_;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> sampler_cache_;
  rhi::Buffer materials_, instance_info_, geometry_info_, env_rgb_, env_alias_;
  rhi::AccelerationStructure tlas_;
};

}  // namespace vpt
