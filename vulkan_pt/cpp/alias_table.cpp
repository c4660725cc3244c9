#include "alias_table.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace vpt {

AliasTable build_alias_table(const double* w, size_t n) {
  if (n == 0) throw std::invalid_argument("alias table needs at least one weight");
  if (n > (size_t(1) << 32) - 1) throw std::invalid_argument("alias table too large");
  AliasTable t;
  t.q.assign(n, 1.0f);
  t.alias.resize(n);
  t.pmf.assign(n, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(w[i]) || w[i] < 0) {
      throw std::invalid_argument("alias table weight " + std::to_string(i) +
                                  " is negative or not finite");
    }
    t.total += w[i];
    t.alias[i] = static_cast<uint32_t>(i);
  }
  if (t.total <= 0) return t;
  // Vose: scaled weights n * p_i; pair each under-full bucket with an over-full donor.
  std::vector<double> scaled(n);
  std::vector<uint32_t> small, large;
  small.reserve(n);
  large.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    t.pmf[i] = static_cast<float>(w[i] / t.total);
    scaled[i] = w[i] / t.total * double(n);
    (scaled[i] < 1.0 ? small : large).push_back(static_cast<uint32_t>(i));
  }
  while (!small.empty() && !large.empty()) {
    const uint32_t s = small.back();
    small.pop_back();
    const uint32_t l = large.back();
    t.q[s] = static_cast<float>(scaled[s]);
    t.alias[s] = l;
    scaled[l] -= 1.0 - scaled[s];
    if (scaled[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // Leftovers are 1 up to rounding: they keep themselves with probability 1.
  for (uint32_t i : small) t.q[i] = 1.0f;
  for (uint32_t i : large) t.q[i] = 1.0f;
  return t;
}

namespace {

// Rows [y0, y1) of one pass; pass 0: luminance and the column max into `cols`; pass 1: the row
// max times sin(theta) into `w`. Rows are independent within a pass.
void weights_rows(int pass, const float* rgb, size_t width, size_t height,
                  const double luminance[3], std::vector<double>& cols, std::vector<double>& w,
                  size_t y0, size_t y1) {
  const double pi = 3.14159265358979323846;
  std::vector<double> lum(pass == 0 ? width : 0);
  for (size_t y = y0; y < y1; ++y) {
    if (pass == 0) {
      const float* row = rgb + y * width * 3;
      for (size_t x = 0; x < width; ++x) {
        const double l = double(row[3 * x]) * luminance[0] +
                         double(row[3 * x + 1]) * luminance[1] +
                         double(row[3 * x + 2]) * luminance[2];
        lum[x] = std::max(l, 0.0);
      }
      double* out = cols.data() + y * width;
      for (size_t x = 0; x < width; ++x) {
        const double left = lum[x == 0 ? width - 1 : x - 1];
        const double right = lum[x + 1 == width ? 0 : x + 1];
        out[x] = std::max(std::max(left, lum[x]), right);
      }
    } else {
      const double* up = cols.data() + (y == 0 ? 0 : y - 1) * width;
      const double* mid = cols.data() + y * width;
      const double* down = cols.data() + (y + 1 == height ? y : y + 1) * width;
      const double s = std::sin(pi * (double(y) + 0.5) / double(height));
      double* out = w.data() + y * width;
      for (size_t x = 0; x < width; ++x) out[x] = std::max(std::max(up[x], mid[x]), down[x]) * s;
    }
  }
}

}  // namespace

std::vector<double> env_sampling_weights(const float* rgb, size_t width, size_t height,
                                         const double luminance[3]) {
  const size_t n = width * height;
  std::vector<double> cols(n), w(n);
  // Large maps: each pass on two threads, the rows split in halves (memory-bound streaming).
  const bool split = n >= (size_t(1) << 20) && std::thread::hardware_concurrency() > 1;
  for (int pass = 0; pass < 2; ++pass) {
    if (!split) {
      weights_rows(pass, rgb, width, height, luminance, cols, w, 0, height);
      continue;
    }
    const size_t half = height / 2;
    std::thread other(
        [&, pass] { weights_rows(pass, rgb, width, height, luminance, cols, w, 0, half); });
    weights_rows(pass, rgb, width, height, luminance, cols, w, half, height);
    other.join();
  }
  return w;
}

}  // namespace vpt
