// Lat-long environment in Mitsuba's envmap convention: lookup with its bilinear filtering, and
// importance sampling by an alias table over texels proportional to luminance * sin(theta).
//
// The includer defines ENV_RADIANCE(i) (vec3 of texel i, row-major, row 0 = +Y),
// ENV_ALIAS_Q(i), ENV_ALIAS_IDX(i) and ENV_PMF(i) before including this file.
#ifndef VPT_ENV_GLSL
#define VPT_ENV_GLSL

#include "common.glsl"

struct EnvInfo {
  uint width;
  uint height;
  float cos_rot;  // rotation of the map about world +Y
  float sin_rot;
  float scale;
};

vec3 env_world_to_local(EnvInfo e, vec3 d) {
  return vec3(e.cos_rot * d.x - e.sin_rot * d.z, d.y, e.sin_rot * d.x + e.cos_rot * d.z);
}

vec3 env_local_to_world(EnvInfo e, vec3 d) {
  return vec3(e.cos_rot * d.x + e.sin_rot * d.z, d.y, -e.sin_rot * d.x + e.cos_rot * d.z);
}

vec2 env_direction_to_uv(vec3 d) {
  float u = atan(d.x, -d.z) * (1.0 / TWO_PI);
  u = u < 0.0 ? u + 1.0 : u;
  u = u >= 1.0 ? 0.0 : u;
  // atan2 rather than acos: lavapipe's acos is off by up to 1.6e-4 rad (GLSL allows it),
  // which moved directions across texel rows between env_sample and env_pdf.
  float v = atan(length(d.xz), d.y) * INV_PI;
  return vec2(u, v);
}

vec3 env_uv_to_direction(vec2 uv) {
  float phi = uv.x * TWO_PI;
  float theta = uv.y * PI;
  float st = sin(theta);
  return vec3(sin(phi) * st, cos(theta), -cos(phi) * st);
}

vec3 env_texel(EnvInfo e, int x, int y) { return ENV_RADIANCE(uint(y) * e.width + uint(x)); }

// Bilinear: periodic and texel-centred in u; align-corners (row y at v = y / (H - 1)), clamped, in v.
vec3 env_eval(EnvInfo e, vec3 dir_world) {
  vec2 uv = env_direction_to_uv(env_world_to_local(e, dir_world));
  int w = int(e.width);
  int h = int(e.height);
  float fx = uv.x * float(w) - 0.5;
  float x0f = floor(fx);
  float tx = fx - x0f;
  int x0 = ((int(x0f) % w) + w) % w;
  int x1 = (x0 + 1) % w;
  float fy = uv.y * float(h - 1);
  int y0 = clamp(int(floor(fy)), 0, max(h - 2, 0));
  float ty = clamp(fy - float(y0), 0.0, 1.0);
  int y1 = min(y0 + 1, h - 1);
  vec3 top = mix(env_texel(e, x0, y0), env_texel(e, x1, y0), tx);
  vec3 bottom = mix(env_texel(e, x0, y1), env_texel(e, x1, y1), tx);
  return mix(top, bottom, ty) * e.scale;
}

// Solid-angle pdf of sampling dir_world with env_sample.
float env_pdf(EnvInfo e, vec3 dir_world) {
  vec3 d = env_world_to_local(e, dir_world);
  float sin_theta = length(d.xz);  // sqrt(1 - y^2) loses precision near the poles
  if (sin_theta <= 0.0) return 0.0;
  vec2 uv = env_direction_to_uv(d);
  uint x = min(uint(uv.x * float(e.width)), e.width - 1u);
  uint y = min(uint(uv.y * float(e.height)), e.height - 1u);
  float n = float(e.width) * float(e.height);
  return ENV_PMF(y * e.width + x) * n / (2.0 * PI * PI * sin_theta);
}

struct EnvSample {
  vec3 dir;  // world space
  float pdf; // solid angle
  uint texel;
};

// r_index: full 32 bits pick the bucket (maps of more than 2^24 texels stay reachable);
// r_coin decides bucket vs alias; (r_u, r_v) place the direction uniformly in the texel's domain.
EnvSample env_sample(EnvInfo e, uint r_index, float r_coin, float r_u, float r_v) {
  uint n = e.width * e.height;
  uint hi, lo;
  umulExtended(r_index, n, hi, lo);
  uint i = hi;
  if (r_coin >= ENV_ALIAS_Q(i)) i = ENV_ALIAS_IDX(i);
  uint x = i % e.width;
  uint y = i / e.width;
  vec2 uv = vec2((float(x) + r_u) / float(e.width), (float(y) + r_v) / float(e.height));
  EnvSample s;
  s.texel = i;
  s.dir = env_local_to_world(e, env_uv_to_direction(uv));
  // The pdf of the final direction by the very function the miss shader's MIS uses, so NEE and
  // BSDF sampling weight every direction with one light pdf (float rounding at a cell edge could
  // otherwise give one direction the pmf of two neighbouring cells).
  s.pdf = env_pdf(e, s.dir);
  return s;
}

#endif
