// Multiple importance sampling weights.
#ifndef VPT_MIS_GLSL
#define VPT_MIS_GLSL

// Power heuristic (beta = 2) for the strategy with pdf a against one with pdf b, written as a
// ratio so that huge pdfs (near-specular lobes) do not overflow when squared.
float power_heuristic(float a, float b) {
  if (a <= 0.0) return 0.0;
  if (b <= 0.0) return 1.0;
  float r = b / a;
  return 1.0 / (1.0 + r * r);
}

#endif
