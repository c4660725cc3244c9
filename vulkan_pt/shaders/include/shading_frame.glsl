// The local shading frame of a surface point (normal +Z = the shading normal) and the rule that
// keeps light from leaking through the geometry.
#ifndef VPT_SHADING_FRAME_GLSL
#define VPT_SHADING_FRAME_GLSL

#include "common.glsl"

struct ShadingFrame {
  vec3 ng;  // geometric normal, facing the incoming ray
  vec3 ns;  // shading normal (after ensure_normal_consistency)
  vec3 tangent;
  vec3 bitangent;
};

ShadingFrame shading_frame(vec3 ng, vec3 ns) {
  ShadingFrame f;
  f.ng = ng;
  f.ns = ns;
  make_basis(ns, f.tangent, f.bitangent);
  return f;
}

vec3 frame_to_local(ShadingFrame f, vec3 v) { return to_local(v, f.tangent, f.bitangent, f.ns); }
vec3 frame_to_world(ShadingFrame f, vec3 v) { return to_world(v, f.tangent, f.bitangent, f.ns); }

// Directions count only above both the geometric and the shading surface: no light leaks.
bool direction_valid(ShadingFrame f, vec3 l) { return dot(l, f.ng) > 0.0 && dot(l, f.ns) > 0.0; }

#endif
