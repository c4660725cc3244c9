// Visibility for next-event estimation. Defined by the includer: the closest-hit traces a shadow
// ray; the test kernels' shim sees an unoccluded sky and counts the calls.
#ifndef VPT_SHADOW_RAY_GLSL
#define VPT_SHADOW_RAY_GLSL

bool visible(vec3 origin, vec3 dir);  // true when nothing blocks origin + t dir, t > 0

#endif
