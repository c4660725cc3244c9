#version 460
#extension GL_GOOGLE_include_directive : require
// Environment sampling of include/env.glsl on arrays: alias-table sampling, pdf and lookup.
layout(set = 0, binding = 0, std430) readonly buffer AliasQ { float env_q[]; };
layout(set = 0, binding = 1, std430) readonly buffer AliasIdx { uint env_alias[]; };
layout(set = 0, binding = 2, std430) readonly buffer AliasPmf { float env_pmf[]; };
layout(set = 0, binding = 3, std430) readonly buffer Radiance { float env_rgb[]; };

#define ENV_RADIANCE(i) vec3(env_rgb[3u * (i)], env_rgb[3u * (i) + 1u], env_rgb[3u * (i) + 2u])
#define ENV_ALIAS_Q(i) env_q[(i)]
#define ENV_ALIAS_IDX(i) env_alias[(i)]
#define ENV_PMF(i) env_pmf[(i)]
#include "include/env.glsl"
#include "kernel_common.glsl"

const uint OP_SAMPLE = 0u;    // env_sample(r_index, coin, u, v)
const uint OP_EVALUATE = 1u;  // env_pdf and env_eval of a world direction

struct EnvOut {
  vec4 a;   // OP_SAMPLE: (dir, pdf); OP_EVALUATE: (radiance, pdf)
  uvec4 b;  // OP_SAMPLE: (texel, -, -, -)
};

// OP_SAMPLE: (r_index, coin, u, v) with the floats as bits; OP_EVALUATE: (dir as bits, -).
layout(set = 0, binding = 4, std430) readonly buffer Inputs { uvec4 inputs[]; };
layout(set = 0, binding = 5, std430) writeonly buffer Outputs { EnvOut outputs[]; };
layout(push_constant) uniform Push {
  uint n;
  uint op;
  uint width;
  uint height;
  float cos_rot;
  float sin_rot;
  float scale;
} pc;

void main() {
  uint i = thread_index();
  if (i >= pc.n) return;
  EnvInfo e;
  e.width = pc.width;
  e.height = pc.height;
  e.cos_rot = pc.cos_rot;
  e.sin_rot = pc.sin_rot;
  e.scale = pc.scale;
  uvec4 x = inputs[i];
  EnvOut o;
  o.b = uvec4(0u);
  if (pc.op == OP_SAMPLE) {
    EnvSample s = env_sample(e, x.x, uintBitsToFloat(x.y), uintBitsToFloat(x.z),
                             uintBitsToFloat(x.w));
    o.a = vec4(s.dir, s.pdf);
    o.b.x = s.texel;
  } else {
    vec3 d = uintBitsToFloat(x.xyz);
    o.a = vec4(env_eval(e, d), env_pdf(e, d));
  }
  outputs[i] = o;
}
