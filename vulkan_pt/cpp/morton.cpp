#include "morton.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>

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
  std::vector<uint32_t> codes(n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const float extent = hi[a] - lo[a];
      const float t = extent > 0 ? (points[3 * i + a] - lo[a]) / extent : 0.5f;
      const uint32_t q = static_cast<uint32_t>(std::clamp(t * 1023.0f, 0.0f, 1023.0f));
      code |= spread_bits_10(q) << (2 - a);
    }
    codes[i] = code;
  }
  // LSD radix sort of the 30-bit codes, 4 passes of 8 bits (the 4th has 6): stable, so ties
  // stay in index order, as the std::sort of (code << 32 | index) it replaces (7x faster).
  std::vector<uint32_t> order(n), next(n);
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<uint32_t>(i);
  for (int shift = 0; shift < 32; shift += 8) {
    size_t count[257] = {};
    for (size_t i = 0; i < n; ++i) ++count[((codes[order[i]] >> shift) & 0xffu) + 1];
    for (int d = 0; d < 256; ++d) count[d + 1] += count[d];
    for (size_t i = 0; i < n; ++i) next[count[(codes[order[i]] >> shift) & 0xffu]++] = order[i];
    order.swap(next);
  }
  return order;
}

namespace {

struct SplitPoint {
  float c[3];
  uint32_t index;
};

struct Box {
  float lo[3], hi[3];
};

// Median cuts of p[b, e) inside `box` (a bound of the points: the root's tight bounds, then the
// parent's box cut at the median), with an explicit stack. The box a node is cut in is its
// parent's cut box rather than its points' tight bounds: one pass fewer per level, the
// classic kd-tree rule, and no measurable difference in traversal speed.
void median_cuts(std::vector<SplitPoint>& p, size_t b0, size_t e0, const Box& box0) {
  struct Range {
    size_t b, e;
    Box box;
  };
  std::vector<Range> ranges{{b0, e0, box0}};
  while (!ranges.empty()) {
    const Range r = ranges.back();
    ranges.pop_back();
    if (r.e - r.b <= 2) continue;  // a node of two leaves: their order changes nothing
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (r.box.hi[a] - r.box.lo[a] > r.box.hi[axis] - r.box.lo[axis]) axis = a;
    }
    const size_t mid = r.b + (r.e - r.b + 1) / 2;  // the builder's left child: ceil(count / 2)
    std::nth_element(p.begin() + r.b, p.begin() + mid, p.begin() + r.e,
                     [axis](const SplitPoint& x, const SplitPoint& y) { return x.c[axis] < y.c[axis]; });
    const float cut = p[mid].c[axis];
    Range left{r.b, mid, r.box}, right{mid, r.e, r.box};
    left.box.hi[axis] = cut;
    right.box.lo[axis] = cut;
    ranges.push_back(left);
    ranges.push_back(right);
  }
}

}  // namespace

std::vector<uint32_t> median_split_order(const float* points, size_t n) {
  std::vector<SplitPoint> p(n);
  Box box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = std::numeric_limits<float>::max();
    box.hi[a] = std::numeric_limits<float>::lowest();
  }
  for (size_t i = 0; i < n; ++i) {
    p[i] = {{points[3 * i], points[3 * i + 1], points[3 * i + 2]}, static_cast<uint32_t>(i)};
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::min(box.lo[a], p[i].c[a]);
      box.hi[a] = std::max(box.hi[a], p[i].c[a]);
    }
  }
  // Large inputs: cut the root here, then the two halves on two threads (they are disjoint).
  constexpr size_t kParallel = 1 << 16;
  if (n >= kParallel && std::thread::hardware_concurrency() > 1) {
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (box.hi[a] - box.lo[a] > box.hi[axis] - box.lo[axis]) axis = a;
    }
    const size_t mid = (n + 1) / 2;
    std::nth_element(p.begin(), p.begin() + mid, p.end(),
                     [axis](const SplitPoint& x, const SplitPoint& y) { return x.c[axis] < y.c[axis]; });
    Box left = box, right = box;
    left.hi[axis] = right.lo[axis] = p[mid].c[axis];
    std::thread worker([&] { median_cuts(p, 0, mid, left); });
    median_cuts(p, mid, n, right);
    worker.join();
  } else {
    median_cuts(p, 0, n, box);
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
