// Random numbers: Sobol (Joe-Kuo, 128 dims, Gray-code order as scipy) with a per-pixel
// Cranley-Patterson rotation from a blue-noise texture, golden-ratio temporal scrambling and a
// per-render random shift; PCG hashing for dimensions >= 128 and as the alternative sampler.
//
// The includer defines SOBOL_V(i) (uint, the [dim][bit] direction numbers) and BLUE_NOISE(i)
// (uint offsets of a 128x128 texture, row-major) before including this file.
//
// Everything happens on 32-bit integers modulo 2^32 (a rotation of the torus), and the float is
// made from the top 24 bits, so every value is exactly in [0, 1) for every sample index and
// frame seed: no float(frame_seed) * 0.618 that loses precision, no u32 / 2^32 rounding to 1.
#ifndef VPT_RANDOM_GLSL
#define VPT_RANDOM_GLSL

const uint SOBOL_DIMS = 128u;
const uint BLUE_NOISE_SIZE = 128u;
const uint GOLDEN_U32 = 0x9E3779B9u;  // fract(golden ratio) * 2^32

uint pcg_hash(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

uint hash_combine(uint a, uint b) { return pcg_hash(a ^ (b + 0x9E3779B9u + (a << 6) + (a >> 2))); }

float u32_to_unit_float(uint x) { return float(x >> 8) * (1.0 / 16777216.0); }

uint sobol_u32(uint dim, uint index) {
  uint gray = index ^ (index >> 1);
  uint x = 0u;
  uint base = dim * 32u;
  while (gray != 0u) {
    int bit = findLSB(gray);
    x ^= SOBOL_V(base + uint(bit));
    gray &= gray - 1u;
  }
  return x;
}

uint pcg_u32(uint dim, uint sample_index, uvec2 pixel, uint seed_key) {
  return hash_combine(hash_combine(hash_combine(hash_combine(seed_key, pixel.x), pixel.y),
                                   sample_index), dim);
}

// use_pcg: the plain PCG sampler for every dimension (the comparison sampler).
uint rand_u32(uint dim, uint sample_index, uvec2 pixel, uint frame_seed, uint seed_key,
              bool use_pcg) {
  if (use_pcg || dim >= SOBOL_DIMS) return pcg_u32(dim, sample_index, pixel, seed_key);
  uint bx = (pixel.x + dim * 73u) % BLUE_NOISE_SIZE;
  uint by = (pixel.y + dim * 127u) % BLUE_NOISE_SIZE;
  // The temporal term uses the frame seed of the accumulation's first sample, so that one
  // pixel's samples stay one (rotated) Sobol sequence; a rotation that changed every frame (the
  // seed's design) turns it into Sobol + k * golden ratio, less uniform than random numbers.
  uint rotation = BLUE_NOISE(by * BLUE_NOISE_SIZE + bx)        // spatial decorrelation
                  + (frame_seed - sample_index) * GOLDEN_U32  // temporal scrambling
                  + hash_combine(seed_key, dim);              // independent shift per seed
  return sobol_u32(dim, sample_index) + rotation;
}

float rand_pt(uint dim, uint sample_index, uvec2 pixel, uint frame_seed, uint seed_key,
              bool use_pcg) {
  return u32_to_unit_float(rand_u32(dim, sample_index, pixel, frame_seed, seed_key, use_pcg));
}

#endif
