#version 460
#extension GL_GOOGLE_include_directive : require
// The path tracer's random numbers (include/random.glsl) on arrays.
layout(set = 0, binding = 0, std430) readonly buffer Sobol { uint sobol_v[]; };
layout(set = 0, binding = 1, std430) readonly buffer BlueNoise { uint blue_noise[]; };

#define SOBOL_V(i) sobol_v[(i)]
#define BLUE_NOISE(i) blue_noise[(i)]
#include "include/random.glsl"
#include "kernel_common.glsl"

const uint OP_RAND = 0u;        // rand_u32 and rand_pt
const uint OP_SOBOL = 1u;       // sobol_u32(dim, sample_index)
const uint OP_UNIT_FLOAT = 2u;  // u32_to_unit_float(dim field)

struct RandIn {
  uint dim;
  uint sample_index;
  uint px;
  uint py;
  uint frame_seed;
  uint seed_key;
  uint use_pcg;
  uint pad;
};

layout(set = 0, binding = 2, std430) readonly buffer Inputs { RandIn inputs[]; };
layout(set = 0, binding = 3, std430) writeonly buffer Outputs { uvec2 outputs[]; };  // (u32, float bits)
layout(push_constant) uniform Push {
  uint n;
  uint op;
} pc;

void main() {
  uint i = thread_index();
  if (i >= pc.n) return;
  RandIn x = inputs[i];
  uvec2 o = uvec2(0u);
  if (pc.op == OP_RAND) {
    uvec2 pixel = uvec2(x.px, x.py);
    bool pcg = x.use_pcg != 0u;
    o.x = rand_u32(x.dim, x.sample_index, pixel, x.frame_seed, x.seed_key, pcg);
    o.y = floatBitsToUint(rand_pt(x.dim, x.sample_index, pixel, x.frame_seed, x.seed_key, pcg));
  } else if (pc.op == OP_SOBOL) {
    o.x = sobol_u32(x.dim, x.sample_index);
  } else {
    o.y = floatBitsToUint(u32_to_unit_float(x.dim));
  }
  outputs[i] = o;
}
