#version 460
#extension GL_GOOGLE_include_directive : require
// Shadow miss: nothing blocks the shadow ray.
#include "include/bindings.glsl"

layout(location = 1) rayPayloadInEXT ShadowPayload shadow;

void main() { shadow.visible = 1u; }
