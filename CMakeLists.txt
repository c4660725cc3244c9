cmake_minimum_required(VERSION 3.18)
project(vulkan_pt_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(Vulkan REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# The RHI layer knows nothing of path tracing; the pass knows nothing of glTF.
add_library(vpt_rhi STATIC
  vulkan_pt/cpp/rhi/context.cpp
  vulkan_pt/cpp/rhi/resources.cpp
  vulkan_pt/cpp/rhi/accel.cpp
  vulkan_pt/cpp/rhi/pipeline.cpp
  vulkan_pt/cpp/rhi/pipeline_cache.cpp
  vulkan_pt/cpp/rhi/descriptors.cpp)
target_include_directories(vpt_rhi PUBLIC vulkan_pt/cpp)
target_link_libraries(vpt_rhi PUBLIC Vulkan::Vulkan)
target_compile_options(vpt_rhi PRIVATE -Wall -Wextra)

nanobind_add_module(_core NB_STATIC
  vulkan_pt/cpp/module.cpp
  vulkan_pt/cpp/gpu_scene.cpp
  vulkan_pt/cpp/reference_view_pass.cpp
  vulkan_pt/cpp/compute_kernel.cpp
  vulkan_pt/cpp/alias_table.cpp
  vulkan_pt/cpp/morton.cpp
  vulkan_pt/cpp/device_layouts.cpp)
# host_device.h: the layouts the shaders and the host share, in the shader include directory.
target_include_directories(_core PRIVATE vulkan_pt/shaders/include)
target_link_libraries(_core PRIVATE vpt_rhi)
target_compile_options(_core PRIVATE -Wall -Wextra)
install(TARGETS _core LIBRARY DESTINATION vulkan_pt)
