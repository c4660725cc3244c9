// Spatial ordering of primitives before an acceleration-structure build: lavapipe's builder
// splits at the median in submission order, so the order submitted is the tree obtained.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vpt {

// Permutation that sorts the points (n x 3 floats) by their 30-bit Morton code in their bounds.
std::vector<uint32_t> morton_order(const float* points, size_t n);

// Permutation for a builder that splits at the median of the submission order (lavapipe: left
// child = the first ceil(n / 2) primitives, recursively): at every node of that balanced tree the
// two halves are the two sides of the median of the points along the longest axis of their
// bounds, so each box the builder makes holds a compact half (a kd-tree's median cut) instead
// of the Morton curve's arbitrary cut at the count median.
std::vector<uint32_t> median_split_order(const float* points, size_t n);

enum class PrimitiveOrder : uint32_t { Morton = 0, MedianSplit = 1 };

// Reorders triangles (indices n x 3) by `order` of their centroids, in place.
void sort_triangles(const float* positions, size_t vertex_stride_floats, uint32_t* indices,
                    size_t triangle_count, PrimitiveOrder order);

}  // namespace vpt
