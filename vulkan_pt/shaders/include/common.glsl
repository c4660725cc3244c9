// Constants and small helpers shared by every stage and by the compute kernels.
#ifndef VPT_COMMON_GLSL
#define VPT_COMMON_GLSL

const float PI = 3.14159265358979323846;
const float INV_PI = 0.31830988618379067154;
const float TWO_PI = 6.28318530717958647692;
const float FLT_INF = 1.0 / 0.0;

// Rec.709 luminance, the weights Mitsuba uses for its envmap sampling distribution.
float luminance(vec3 c) { return dot(c, vec3(0.212671, 0.715160, 0.072169)); }

float max3(vec3 v) { return max(v.x, max(v.y, v.z)); }

float sqr(float x) { return x * x; }

// Orthonormal basis around n (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
void make_basis(vec3 n, out vec3 t, out vec3 b) {
  float s = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (s + n.z);
  float c = n.x * n.y * a;
  t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
  b = vec3(c, s + n.y * n.y * a, -n.y);
}

vec3 to_local(vec3 v, vec3 t, vec3 b, vec3 n) { return vec3(dot(v, t), dot(v, b), dot(v, n)); }
vec3 to_world(vec3 v, vec3 t, vec3 b, vec3 n) { return v.x * t + v.y * b + v.z * n; }

#endif
