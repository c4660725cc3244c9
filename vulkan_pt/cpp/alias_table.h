// Walker/Vose alias table, built in O(n) on the host for environment-map importance sampling.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vpt {

struct AliasTable {
  std::vector<float> q;          // probability of keeping bucket i
  std::vector<uint32_t> alias;   // the bucket taken otherwise
  std::vector<float> pmf;        // w_i / sum(w), for pdf evaluation in the shader
  double total = 0.0;            // sum(w); 0 means nothing to sample
};

// weights must be finite and non-negative (checked); an all-zero input gives total == 0.
AliasTable build_alias_table(const double* weights, size_t n);

// The env map's sampling weights (gpu_scene.env_sampling_weights documents the rule): per
// texel of an (height x width x 3) float map, the largest non-negative luminance of its 3 x 3
// neighbourhood (columns periodic, rows clamped) times sin(theta at the row's centre).
// `luminance`: the RGB weights. In two streaming passes: numpy's rolls and pads took 5 s at
// 8k x 4k.
std::vector<double> env_sampling_weights(const float* rgb, size_t width, size_t height,
                                         const double luminance[3]);

}  // namespace vpt
