#include "morton.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace vpt {

namespace {

uint32_t spread_bits_10(uint32_t v) {  // 10 bits -> every third bit of 30
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

}  // namespace

std::vector<uint32_t> morton_order(const float* points, size_t n) {
  float lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<float>::max();
    hi[a] = std::numeric_limits<float>::lowest();
  }
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], points[3 * i + a]);
      hi[a] = std::max(hi[a], points[3 * i + a]);
    }
  }
  std::vector<uint64_t> keys(n);  // code << 32 | index: a sort on one integer, stable by index
  for (size_t i = 0; i < n; ++i) {
    uint32_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const float extent = hi[a] - lo[a];
      const float t = extent > 0 ? (points[3 * i + a] - lo[a]) / extent : 0.5f;
      const uint32_t q = static_cast<uint32_t>(std::clamp(t * 1023.0f, 0.0f, 1023.0f));
      code |= spread_bits_10(q) << (2 - a);
    }
    keys[i] = (uint64_t(code) << 32) | uint64_t(i);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<uint32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<uint32_t>(keys[i] & 0xffffffffu);
  return order;
}

std::vector<uint32_t> median_split_order(const float* points, size_t n) {
  struct Point {
    float c[3];
    uint32_t index;
  };
  std::vector<Point> p(n);
  for (size_t i = 0; i < n; ++i) {
    p[i] = {{points[3 * i], points[3 * i + 1], points[3 * i + 2]}, static_cast<uint32_t>(i)};
  }
  std::vector<std::pair<size_t, size_t>> ranges{{0, n}};  // [begin, end), an explicit stack
  while (!ranges.empty()) {
    const auto [b, e] = ranges.back();
    ranges.pop_back();
    if (e - b <= 2) continue;  // a node of two leaves: their order changes nothing
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::numeric_limits<float>::max();
      hi[a] = std::numeric_limits<float>::lowest();
    }
    for (size_t i = b; i < e; ++i) {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[i].c[a]);
        hi[a] = std::max(hi[a], p[i].c[a]);
      }
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    }
    const size_t mid = b + (e - b + 1) / 2;  // the builder's left child: ceil(count / 2)
    std::nth_element(p.begin() + b, p.begin() + mid, p.begin() + e,
                     [axis](const Point& x, const Point& y) { return x.c[axis] < y.c[axis]; });
    ranges.push_back({b, mid});
    ranges.push_back({mid, e});
  }
  std::vector<uint32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = p[i].index;
  return order;
}

void sort_triangles(const float* positions, size_t stride, uint32_t* indices,
                    size_t triangle_count, PrimitiveOrder kind) {
  std::vector<float> centroids(triangle_count * 3);
  for (size_t t = 0; t < triangle_count; ++t) {
    for (int a = 0; a < 3; ++a) {
      float s = 0;
      for (int k = 0; k < 3; ++k) s += positions[size_t(indices[3 * t + k]) * stride + a];
      centroids[3 * t + a] = s / 3.0f;
    }
  }
  const auto order = kind == PrimitiveOrder::MedianSplit
                         ? median_split_order(centroids.data(), triangle_count)
                         : morton_order(centroids.data(), triangle_count);
  std::vector<uint32_t> sorted(triangle_count * 3);
  for (size_t t = 0; t < triangle_count; ++t) {
    for (int k = 0; k < 3; ++k) sorted[3 * t + k] = indices[3 * size_t(order[t]) + k];
  }
  std::copy(sorted.begin(), sorted.end(), indices);
}

}  // namespace vpt
