// The host side of shaders/include/host_device.h: the shared structs in namespace vpt::device,
// and their sizes and field offsets as the compiler laid them out (for the Python packing to
// check itself against).
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "host_device.h"

namespace vpt {

struct StructLayout {
  size_t size = 0;
  std::map<std::string, size_t> fields;  // name -> byte offset
};

// Every struct of host_device.h, by its GLSL name.
std::map<std::string, StructLayout> device_layouts();

// The constants of host_device.h (VERTEX_FLOATS, ALPHA_MODE_*, PASS_FLAG_*).
std::map<std::string, uint32_t> device_constants();

}  // namespace vpt
