// Spatial ordering of primitives before an acceleration-structure build: lavapipe's builder
// splits at the median in submission order, so the order submitted is the tree obtained.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vpt {

// Permutation that sorts the points (n x 3 floats) by their 30-bit Morton code in their bounds.
std::vector<uint32_t> morton_order(const float* points, size_t n);

// Reorders triangles (indices n x 3) by the Morton order of their centroids, in place.
void sort_triangles_morton(const float* positions, size_t vertex_stride_floats,
                           uint32_t* indices, size_t triangle_count);

}  // namespace vpt
