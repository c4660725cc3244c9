#version 460
#extension GL_GOOGLE_include_directive : require
// include/mis.glsl's power heuristic on arrays of pdf pairs, both ways round.
#include "include/mis.glsl"
#include "kernel_common.glsl"

layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec2 inputs[]; };    // (a, b)
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec2 outputs[]; };  // (w(a, b), w(b, a))
layout(push_constant) uniform Push {
  uint n;
} pc;

void main() {
  uint i = thread_index();
  if (i >= pc.n) return;
  vec2 x = inputs[i];
  outputs[i] = vec2(power_heuristic(x.x, x.y), power_heuristic(x.y, x.x));
}
