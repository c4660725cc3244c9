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

}  // namespace vpt
