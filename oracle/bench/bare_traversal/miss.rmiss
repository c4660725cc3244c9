#version 460
#extension GL_GOOGLE_include_directive : require
// Bare-traversal miss (benchmark only): the path ends, no environment lookup.
#include "include/bindings.glsl"

layout(location = 0) rayPayloadInEXT PathPayload path;

void main() {
  path.terminate = 1u;
  path.radiance = vec3(0.0);
  path.albedo = vec3(0.0);
  path.normal = vec3(0.0);
}
