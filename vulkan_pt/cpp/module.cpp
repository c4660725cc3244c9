// Python bindings (nanobind): the RHI context, the GpuScene, the ReferenceViewPass over it, the
// compute-kernel harness, the host-side alias table and the host/device layouts. Arrays cross as numpy arrays, copied once.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/map.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <cstring>

#include "alias_table.h"
#include "compute_kernel.h"
#include "device_layouts.h"
#include "gpu_scene.h"
#include "morton.h"
#include "reference_view_pass.h"
#include "rhi/context.h"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

template <typename T>
using CArray = nb::ndarray<const T, nb::c_contig, nb::device::cpu>;

rhi::Spirv to_spirv(const nb::bytes& b) {
  if (b.size() % 4 != 0) throw std::invalid_argument("SPIR-V size is not a multiple of 4");
  rhi::Spirv out(b.size() / 4);
  std::memcpy(out.data(), b.c_str(), b.size());
  return out;
}

// A numpy array that owns a heap copy of `data`.
template <typename T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& data, std::vector<size_t> shape) {
  auto* heap = new std::vector<T>(std::move(data));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::ndarray<nb::numpy, T>(heap->data(), shape.size(), shape.data(), owner);
}

std::array<float, 16> mat16(const CArray<float>& a) {
  if (a.size() != 16) throw std::invalid_argument("expected 16 floats (a 4x4 matrix)");
  std::array<float, 16> m{};
  std::memcpy(m.data(), a.data(), sizeof(float) * 16);
  return m;
}

// Binds one of the pass's image read-backs as a (H, W, 4) float32 numpy array.
auto image_reader(std::vector<float> (vpt::ReferenceViewPass::*read)() const) {
  return [read](const vpt::ReferenceViewPass& p) {
    const auto size = p.image_size();  // the images' own size, not the next frame's settings
    return to_numpy((p.*read)(), {size[1], size[0], 4});
  };
}

nb::dict stats_dict(const vpt::RenderStats& s) {
  nb::dict d;
  d["frames"] = s.frames;
  d["rays"] = s.rays;
  d["paths"] = s.paths;
  d["nan_samples"] = s.nan_samples;
  d["inf_samples"] = s.inf_samples;
  d["negative_samples"] = s.negative_samples;
  d["seconds"] = s.seconds;
  return d;
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "Vulkan ray-tracing reference-view pass (C++ host) and kernel harness";

  nb::class_<rhi::Context>(m, "Context")
      .def(nb::new_([](const std::string& device, bool validation) {
             return std::make_shared<rhi::Context>(device, validation);
           }),
           "device"_a = "lavapipe", "validation"_a = false)
      .def_prop_ro("device_name", &rhi::Context::device_name)
      .def_prop_ro("driver_name", &rhi::Context::driver_name)
      .def_prop_ro("is_cpu", &rhi::Context::is_cpu)
      .def_prop_ro("validation_enabled", &rhi::Context::validation_enabled)
      .def_prop_ro("validation_errors", [](const rhi::Context& c) { return c.validation_log().errors; })
      .def_prop_ro("validation_warnings",
                   [](const rhi::Context& c) { return c.validation_log().warnings; })
      .def_prop_ro("validation_messages",
                   [](const rhi::Context& c) { return c.validation_log().messages; })
      .def_prop_ro("max_recursion_depth",
                   [](const rhi::Context& c) { return c.rt_props().max_recursion_depth; })
      .def("use_pipeline_cache", &rhi::Context::use_pipeline_cache, "path"_a,
           "Create pipelines through a VkPipelineCache kept in the file `path`")
      .def_prop_ro("pipeline_cache_loaded_bytes", [](const rhi::Context& c) {
        return c.pipeline_cache() ? c.pipeline_cache()->loaded_bytes() : size_t(0);
      });

  nb::enum_<vpt::SamplerKind>(m, "SamplerKind")
      .value("SOBOL", vpt::SamplerKind::Sobol)
      .value("PCG", vpt::SamplerKind::Pcg);

  nb::class_<vpt::PassSettings>(m, "PassSettings")
      .def(nb::init<>())
      .def_rw("width", &vpt::PassSettings::width)
      .def_rw("height", &vpt::PassSettings::height)
      .def_rw("max_bounces", &vpt::PassSettings::max_bounces)
      .def_rw("max_clamp", &vpt::PassSettings::max_clamp)
      .def_rw("env_sampling", &vpt::PassSettings::env_sampling)
      .def_rw("directional_lights", &vpt::PassSettings::directional_lights)
      .def_rw("sampler", &vpt::PassSettings::sampler)
      .def_rw("seed", &vpt::PassSettings::seed)
      .def_rw("accumulate", &vpt::PassSettings::accumulate)
      .def_rw("nee_only", &vpt::PassSettings::nee_only)
      .def_rw("aux", &vpt::PassSettings::aux);

  nb::enum_<vpt::PrimitiveOrder>(m, "PrimitiveOrder")
      .value("MORTON", vpt::PrimitiveOrder::Morton)
      .value("MEDIAN_SPLIT", vpt::PrimitiveOrder::MedianSplit);

  nb::class_<vpt::GpuScene>(m, "GpuScene")
      .def(nb::new_([](std::shared_ptr<rhi::Context> ctx, vpt::PrimitiveOrder order) {
             return std::make_shared<vpt::GpuScene>(std::move(ctx), order);
           }),
           "context"_a, "order"_a = vpt::PrimitiveOrder::MedianSplit)
      .def(
          "add_mesh",
          [](vpt::GpuScene& sc, CArray<float> vertices, CArray<uint32_t> indices,
             uint32_t material, bool opaque) {
            if (vertices.ndim() != 2 || vertices.shape(1) != vpt::device::VERTEX_FLOATS) {
              throw std::invalid_argument("vertices must be (N, VERTEX_FLOATS) float32");
            }
            if (indices.ndim() != 2 || indices.shape(1) != 3) {
              throw std::invalid_argument("indices must be (M, 3) uint32");
            }
            return sc.add_mesh(vertices.data(), uint32_t(vertices.shape(0)), indices.data(),
                               uint32_t(indices.shape(0)), material, opaque);
          },
          "vertices"_a, "indices"_a, "material"_a, "opaque"_a)
      .def(
          "add_instance",
          [](vpt::GpuScene& sc, uint32_t mesh, CArray<float> m) {
            if (m.size() != 12) throw std::invalid_argument("to_world must be 3x4 float32");
            sc.add_instance(mesh, m.data());
          },
          "mesh"_a, "to_world"_a)
      .def(
          "set_materials",
          [](vpt::GpuScene& sc, nb::bytes data) { sc.set_materials(data.c_str(), data.size()); },
          "data"_a)
      .def(
          "add_texture",
          [](vpt::GpuScene& sc, CArray<uint8_t> px, bool srgb, uint32_t ws, uint32_t wt) {
            if (px.ndim() != 3 || px.shape(2) != 4) {
              throw std::invalid_argument("texture must be (H, W, 4) uint8");
            }
            vpt::TextureDesc d{uint32_t(px.shape(1)), uint32_t(px.shape(0)), srgb, ws, wt};
            return sc.add_texture(px.data(), d);
          },
          "pixels"_a, "srgb"_a, "wrap_s"_a = 10497, "wrap_t"_a = 10497)
      .def(
          "add_texture_f32",
          [](vpt::GpuScene& sc, CArray<float> px, uint32_t ws, uint32_t wt) {
            if (px.ndim() != 3 || px.shape(2) != 4) {
              throw std::invalid_argument("texture must be (H, W, 4) float32");
            }
            vpt::TextureDesc d{uint32_t(px.shape(1)), uint32_t(px.shape(0)), false, ws, wt};
            return sc.add_texture_f32(px.data(), d);
          },
          "pixels"_a, "wrap_s"_a = 10497, "wrap_t"_a = 10497)
      .def(
          "set_environment",
          [](vpt::GpuScene& sc, CArray<float> rgb, CArray<double> weights) {
            if (rgb.ndim() != 3 || rgb.shape(2) != 3) {
              throw std::invalid_argument("environment must be (H, W, 3) float32");
            }
            if (weights.size() != rgb.shape(0) * rgb.shape(1)) {
              throw std::invalid_argument("one sampling weight per environment texel expected");
            }
            sc.set_environment(rgb.data(), uint32_t(rgb.shape(1)), uint32_t(rgb.shape(0)),
                               weights.data());
          },
          "rgb"_a, "weights"_a,
          "Uploads the map and builds its alias table from the cell weights (kept here)")
      .def("build", &vpt::GpuScene::build)
      .def_prop_ro("env_weight_total", &vpt::GpuScene::env_weight_total)
      .def_prop_ro("blas_build_seconds", &vpt::GpuScene::blas_build_seconds)
      .def_prop_ro("blas_order_seconds", &vpt::GpuScene::blas_order_seconds)
      .def_prop_ro("alias_build_seconds", &vpt::GpuScene::alias_build_seconds)
      .def_prop_ro("triangle_count", &vpt::GpuScene::triangle_count);

  nb::class_<vpt::ReferenceViewPass>(m, "ReferenceViewPass")
      .def(nb::new_([](std::shared_ptr<vpt::GpuScene> scene, nb::bytes raygen, nb::bytes miss,
                       nb::bytes shadow_miss, nb::bytes closest_hit, nb::bytes any_hit,
                       CArray<uint32_t> sobol, CArray<uint32_t> blue_noise) {
             vpt::ShaderSet s{to_spirv(raygen), to_spirv(miss), to_spirv(shadow_miss),
                              to_spirv(closest_hit), to_spirv(any_hit)};
             vpt::SamplerTables t{{sobol.data(), sobol.data() + sobol.size()},
                                  {blue_noise.data(), blue_noise.data() + blue_noise.size()}};
             return std::make_shared<vpt::ReferenceViewPass>(std::move(scene), std::move(s),
                                                             std::move(t));
           }),
           "scene"_a, "raygen"_a, "miss"_a, "shadow_miss"_a, "closest_hit"_a, "any_hit"_a,
           "sobol"_a, "blue_noise"_a)
      .def(
          "set_camera",
          [](vpt::ReferenceViewPass& p, CArray<float> c2w, CArray<float> inv_proj, float znear) {
            p.set_camera(mat16(c2w), mat16(inv_proj), znear);
          },
          "camera_to_world"_a, "inv_proj"_a, "znear"_a)
      .def("set_environment_transform", &vpt::ReferenceViewPass::set_environment_transform,
           "rotation_deg"_a, "scale"_a)
      .def(
          "set_lights",
          [](vpt::ReferenceViewPass& p, CArray<float> lights) {
            p.set_lights(std::vector<float>(lights.data(), lights.data() + lights.size()));
          },
          "lights"_a)
      .def_prop_rw("settings", &vpt::ReferenceViewPass::settings,
                   &vpt::ReferenceViewPass::set_settings)
      .def(
          "render",
          [](vpt::ReferenceViewPass& p, uint32_t frames) {
            vpt::RenderStats s;
            {
              nb::gil_scoped_release release;  // lets the denoiser thread run meanwhile
              s = p.render(frames);
            }
            return stats_dict(s);
          },
          "frames"_a)
      .def("reset", &vpt::ReferenceViewPass::reset)
      .def_prop_rw("sample_count", &vpt::ReferenceViewPass::sample_count,
                   &vpt::ReferenceViewPass::set_sample_count)
      .def_prop_rw("frame_seed", &vpt::ReferenceViewPass::frame_seed,
                   &vpt::ReferenceViewPass::set_frame_seed)
      .def_prop_rw("samples_per_launch", &vpt::ReferenceViewPass::samples_per_launch_setting,
                   &vpt::ReferenceViewPass::set_samples_per_launch,
                   "Frames per ray-generation launch; None: the device's default")
      .def_prop_ro("effective_samples_per_launch", &vpt::ReferenceViewPass::samples_per_launch,
                   "What render() uses with the current settings and scene")
      .def("read_accumulation", image_reader(&vpt::ReferenceViewPass::read_accumulation))
      .def("read_albedo", image_reader(&vpt::ReferenceViewPass::read_albedo))
      .def("read_normal", image_reader(&vpt::ReferenceViewPass::read_normal))
      .def("read_denoised", image_reader(&vpt::ReferenceViewPass::read_denoised))
      .def(
          "upload_denoised",
          [](vpt::ReferenceViewPass& p, CArray<float> rgba) { p.upload_denoised(rgba.data(), rgba.size()); },
          "rgba"_a)
      .def("features", &vpt::ReferenceViewPass::features)
      .def("stages", &vpt::ReferenceViewPass::stages)
      .def("sbt_regions", &vpt::ReferenceViewPass::sbt_regions)
      .def_prop_ro("recursion_depth", &vpt::ReferenceViewPass::recursion_depth)
      .def_prop_ro("pipeline_seconds", &vpt::ReferenceViewPass::pipeline_seconds);

  m.def(
      "build_alias_table",
      [](CArray<double> w) {
        auto t = vpt::build_alias_table(w.data(), w.size());
        const size_t n = w.size();
        return nb::make_tuple(to_numpy(std::move(t.q), {n}), to_numpy(std::move(t.alias), {n}),
                              to_numpy(std::move(t.pmf), {n}), t.total);
      },
      "weights"_a, "Vose's O(n) alias table: (q, alias, pmf, total)");

  m.def(
      "layouts",
      [] {
        nb::dict out;
        for (const auto& [name, l] : vpt::device_layouts()) {
          nb::dict fields;
          for (const auto& [field, offset] : l.fields) fields[field.c_str()] = offset;
          nb::dict d;
          d["size"] = l.size;
          d["fields"] = fields;
          out[name.c_str()] = d;
        }
        return out;
      },
      "Sizes and field offsets of the host/device structs (shaders/include/host_device.h)");
  m.attr("MAX_SAMPLES_PER_LAUNCH") = vpt::kMaxSamplesPerLaunch;
  m.def("default_samples_per_launch", &vpt::default_samples_per_launch, "cpu_device"_a,
        "width"_a, "height"_a, "Frames per launch when PassOptions leaves it to the device");
  m.def("constants", &vpt::device_constants, "The constants of shaders/include/host_device.h");

  m.def(
      "morton_order",
      [](CArray<float> points) {
        if (points.ndim() != 2 || points.shape(1) != 3) {
          throw std::invalid_argument("points must be (N, 3) float32");
        }
        const size_t n = points.shape(0);
        return to_numpy(vpt::morton_order(points.data(), n), {n});
      },
      "points"_a, "Permutation by the Morton code of the points (PrimitiveOrder.MORTON)");
  m.def(
      "env_sampling_weights",
      [](CArray<float> rgb, CArray<double> luminance) {
        if (rgb.ndim() != 3 || rgb.shape(2) != 3) {
          throw std::invalid_argument("environment must be (H, W, 3) float32");
        }
        if (luminance.size() != 3) throw std::invalid_argument("luminance must be 3 floats");
        const size_t h = rgb.shape(0), w = rgb.shape(1);
        return to_numpy(vpt::env_sampling_weights(rgb.data(), w, h, luminance.data()), {h * w});
      },
      "rgb"_a, "luminance"_a, "The env map's alias-table weights (gpu_scene.env_sampling_weights)");
  m.def(
      "median_split_order",
      [](CArray<float> points) {
        if (points.ndim() != 2 || points.shape(1) != 3) {
          throw std::invalid_argument("points must be (N, 3) float32");
        }
        const size_t n = points.shape(0);
        return to_numpy(vpt::median_split_order(points.data(), n), {n});
      },
      "points"_a, "Permutation by recursive median cuts (PrimitiveOrder.MEDIAN_SPLIT)");

  nb::class_<vpt::ComputeKernel>(m, "ComputeKernel")
      .def(nb::new_([](std::shared_ptr<rhi::Context> ctx, nb::bytes spirv, uint32_t buffers,
                       uint32_t push_bytes, std::vector<uint32_t> spec) {
             return std::make_shared<vpt::ComputeKernel>(std::move(ctx), to_spirv(spirv), buffers,
                                                         push_bytes, spec);
           }),
           "context"_a, "spirv"_a, "buffer_count"_a, "push_constant_bytes"_a = 0,
           "specialization"_a = std::vector<uint32_t>{})
      .def(
          "run",
          [](vpt::ComputeKernel& k, std::vector<nb::ndarray<nb::c_contig, nb::device::cpu>> arrays,
             std::array<uint32_t, 3> groups, nb::bytes push) {
            std::vector<std::vector<uint8_t>> data(arrays.size());
            std::vector<std::vector<uint8_t>*> ptrs;
            for (size_t i = 0; i < arrays.size(); ++i) {
              const auto* src = static_cast<const uint8_t*>(arrays[i].data());
              data[i].assign(src, src + arrays[i].nbytes());
              ptrs.push_back(&data[i]);
            }
            std::vector<uint8_t> pc(push.c_str(), push.c_str() + push.size());
            {
              nb::gil_scoped_release release;
              k.run(ptrs, groups[0], groups[1], groups[2], pc);
            }
            for (size_t i = 0; i < arrays.size(); ++i) {
              std::memcpy(arrays[i].data(), data[i].data(), data[i].size());  // results in place
            }
          },
          "buffers"_a, "groups"_a, "push_constants"_a = nb::bytes(""));
}
