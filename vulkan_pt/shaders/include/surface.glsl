// Hit-point reconstruction (vertex fetch through buffer references, interpolation, object to
// world), material lookup with textures, the shading-normal rule and the ray-origin offset.
//
// The includer declares the FloatBuffer / UintBuffer buffer references (float v[] / uint v[]),
// the HAS_TEXTURES, HAS_NORMAL_TEXTURES and HAS_EMISSIVE_TEXTURES constants, and defines MATERIAL(i) (a Material), INSTANCE_GEOMETRY(i) (the
// GeometryInfo of a TLAS instance's custom index) and TEXTURE(i) (a sampler2D).
#ifndef VPT_SURFACE_GLSL
#define VPT_SURFACE_GLSL

#include "host_device.h"

struct Vertex {
  vec3 position;
  vec3 normal;
  vec2 uv;
  vec4 tangent;
  vec2 uv1;    // TEXCOORD_1
  vec4 color;  // COLOR_0 (1, 1, 1, 1 without it)
};

Vertex fetch_vertex(FloatBuffer vb, uint i) {
  uint o = i * VERTEX_FLOATS;
  Vertex v;
  v.position = vec3(vb.v[o], vb.v[o + 1u], vb.v[o + 2u]);
  v.normal = vec3(vb.v[o + 3u], vb.v[o + 4u], vb.v[o + 5u]);
  v.uv = vec2(vb.v[o + 6u], vb.v[o + 7u]);
  v.tangent = vec4(vb.v[o + 8u], vb.v[o + 9u], vb.v[o + 10u], vb.v[o + 11u]);
  v.uv1 = vec2(vb.v[o + 12u], vb.v[o + 13u]);
  v.color = vec4(vb.v[o + 14u], vb.v[o + 15u], vb.v[o + 16u], vb.v[o + 17u]);
  return v;
}

struct Triangle {
  Vertex v0, v1, v2;
  uint material;
};

Triangle fetch_triangle(uint instance_custom_index, uint primitive) {
  GeometryInfo g = INSTANCE_GEOMETRY(instance_custom_index);
  UintBuffer ib = UintBuffer(g.indices);
  FloatBuffer vb = FloatBuffer(g.vertices);
  Triangle t;
  t.v0 = fetch_vertex(vb, ib.v[3u * primitive]);
  t.v1 = fetch_vertex(vb, ib.v[3u * primitive + 1u]);
  t.v2 = fetch_vertex(vb, ib.v[3u * primitive + 2u]);
  t.material = g.material;
  return t;
}

vec2 interpolate_uv(Triangle t, vec3 b) { return b.x * t.v0.uv + b.y * t.v1.uv + b.z * t.v2.uv; }

vec2 interpolate_uv1(Triangle t, vec3 b) {
  return b.x * t.v0.uv1 + b.y * t.v1.uv1 + b.z * t.v2.uv1;
}

// A triangle of one colour (every mesh without COLOR_0) gets that colour exactly: the weights
// need not sum to 1 in float32, and white must multiply as exactly 1.
vec4 interpolate_color(Triangle t, vec3 b) {
  if (t.v0.color == t.v1.color && t.v0.color == t.v2.color) return t.v0.color;
  return b.x * t.v0.color + b.y * t.v1.color + b.z * t.v2.color;
}

// Both texture coordinate sets of a hit point; each texture slot picks one and transforms it.
struct SurfaceUV {
  vec2 uv0;
  vec2 uv1;
};

SurfaceUV surface_uv(Triangle t, vec3 b) {
  SurfaceUV s;
  s.uv0 = interpolate_uv(t, b);
  s.uv1 = interpolate_uv1(t, b);
  return s;
}

// The texture coordinate of one slot: its set (texcoord_sets bit), then KHR_texture_transform.
vec2 slot_uv(Material m, uint slot, SurfaceUV s, vec4 row_u, vec4 row_v) {
  vec3 h = vec3(((m.texcoord_sets >> slot) & 1u) != 0u ? s.uv1 : s.uv0, 1.0);
  return vec2(dot(row_u.xyz, h), dot(row_v.xyz, h));
}

vec4 sample_texture(int index, vec2 uv) {
  return textureLod(TEXTURE(index), uv, 0.0);  // LOD 0, as Mitsuba
}

vec2 base_color_uv(Material m, SurfaceUV s) {
  return slot_uv(m, TEX_SLOT_BASE_COLOR, s, m.base_color_uv_u, m.base_color_uv_v);
}

// alpha = base colour factor x texture x COLOR_0 (all linear).
float material_alpha(Material m, SurfaceUV uv, float vertex_alpha) {
  float a = m.base_color.a * vertex_alpha;
  if (HAS_TEXTURES && m.base_color_tex >= 0) {
    a *= sample_texture(m.base_color_tex, base_color_uv(m, uv)).a;
  }
  return a;
}

// glTF alpha: MASK keeps alpha >= cutoff; BLEND keeps the surface with probability alpha.
bool alpha_passes(Material m, Triangle t, vec3 b, float u) {
  float a = material_alpha(m, surface_uv(t, b), interpolate_color(t, b).a);
  if (m.alpha_mode == ALPHA_MODE_MASK) return a >= m.alpha_cutoff;
  if (m.alpha_mode == ALPHA_MODE_BLEND) return u < a;
  return true;
}

// The shading normal may not point below the geometric surface, nor away from the viewer
// (docs/conventions.md "Shading normal"). ng faces v.
vec3 ensure_normal_consistency(vec3 ns, vec3 ng, vec3 v) {
  float d = dot(ns, ng);
  if (d < 0.0) ns = ns - 2.0 * d * ng;
  float c = dot(v, ns);
  if (c < 1e-3) ns = normalize(ns + (1e-3 - c) * v);
  return ns;
}

// Ray origins leave the surface by the rounding-error bound of the hit point (Pharr, Jakob &
// Humphreys, PBRT 3rd ed. 3.9): the point is rebuilt from barycentrics, which puts it on the
// triangle's plane up to gamma(7) sum |b_i v_i| in object space; the instance's affine map adds
// gamma(3) (|M| |p| + |t|) and grows that bound by |M|. The origin moves twice the bound along
// the normal (margin for the intersector's own rounding), rounded one ulp further out.
// Wächter & Binder's fixed 256 ulps, used before, is 2 units at 1e5 from the origin: more than
// a unit sphere's contact gap with a floor, so shadow rays started past the occluder (+1.8 %,
// found by vpt stress, docs/stress.md).
const float RAY_OFFSET_MARGIN = 2.0;
const float RAY_OFFSET_EXTENT_ROUNDOFFS = 16.0;

float fp_gamma(float n) {
  float e = n * 0.5 * 1.1920929e-7;  // n x the unit roundoff 2^-24
  return e / (1.0 - e);
}

vec3 hit_point_error(Triangle t, vec3 b, vec3 p_obj, mat4x3 object_to_world) {
  vec3 e_obj = fp_gamma(7.0) * (abs(b.x * t.v0.position) + abs(b.y * t.v1.position) +
                                abs(b.z * t.v2.position));
  mat3 m = mat3(abs(object_to_world[0]), abs(object_to_world[1]), abs(object_to_world[2]));
  vec3 e = fp_gamma(3.0) * (m * abs(p_obj) + abs(object_to_world[3])) +
           (1.0 + fp_gamma(3.0)) * (m * e_obj);
  // The bound above vanishes where the point's coordinates are exact (a floor at y = 0), but
  // the intersector's own rounding grows with the triangle's extent around the point: a floor
  // of 16 unit roundoffs (8 ulps) of that extent, in every component.
  vec3 ext = m * max(max(abs(t.v0.position - p_obj), abs(t.v1.position - p_obj)),
                     abs(t.v2.position - p_obj));
  return e + fp_gamma(RAY_OFFSET_EXTENT_ROUNDOFFS) * max(ext.x, max(ext.y, ext.z));
}

// The next float from x in the direction of dir's sign (x unchanged where dir is 0).
float next_float_away(float x, float dir) {
  if (dir == 0.0) return x;
  if (x == 0.0) return dir > 0.0 ? 1.4e-45 : -1.4e-45;
  int bits = floatBitsToInt(x);
  return intBitsToFloat(bits + (((x > 0.0) == (dir > 0.0)) ? 1 : -1));
}

vec3 offset_ray(vec3 p, vec3 n, vec3 err) {
  vec3 off = (RAY_OFFSET_MARGIN * dot(abs(n), err)) * n;
  vec3 o = p + off;
  return vec3(next_float_away(o.x, off.x), next_float_away(o.y, off.y),
              next_float_away(o.z, off.z));
}

struct Surface {
  vec3 position;
  vec3 p_error;   // rounding-error bound of position, per component (hit_point_error)
  vec3 ng;        // geometric normal, facing the incoming ray when the side is shaded
  vec3 ns;        // shading normal after ensure_normal_consistency
  vec2 uv;
  vec4 color;     // interpolated COLOR_0
  bool front;     // the ray arrived on the front (counter-clockwise) side
  Material material;
  vec3 base_color;
  float metallic;
  float roughness;
  vec3 emission;
};

// Builds the shading point. ObjectToWorld and WorldToObject are the hit instance's matrices.
Surface make_surface(Triangle t, vec3 bary, mat4x3 object_to_world, mat4x3 world_to_object,
                     vec3 ray_dir) {
  Surface s;
  s.material = MATERIAL(t.material);
  vec3 p_obj = bary.x * t.v0.position + bary.y * t.v1.position + bary.z * t.v2.position;
  s.position = object_to_world * vec4(p_obj, 1.0);
  s.p_error = hit_point_error(t, bary, p_obj, object_to_world);
  // Normals transform by the inverse transpose: n^T * WorldToObject. This keeps the outward
  // side of mirrored (negative-determinant) instances, as glTF's winding rule asks.
  mat3 normal_matrix = transpose(mat3(world_to_object));
  vec3 ng_obj = cross(t.v1.position - t.v0.position, t.v2.position - t.v0.position);
  s.ng = normalize(normal_matrix * ng_obj);
  vec3 n_obj = bary.x * t.v0.normal + bary.y * t.v1.normal + bary.z * t.v2.normal;
  vec3 n = normalize(normal_matrix * n_obj);
  s.uv = interpolate_uv(t, bary);
  SurfaceUV uvs = surface_uv(t, bary);
  s.color = interpolate_color(t, bary);
  vec3 v = -ray_dir;
  s.front = dot(v, s.ng) > 0.0;
  // Double-sided back faces negate the front's (normal-mapped) shading normal, as Mitsuba's
  // twosided adapter does by evaluating the front BSDF with mirrored directions.
  float side = s.front ? 1.0 : -1.0;
  s.ng *= side;

  Material m = s.material;
  s.base_color = m.base_color.rgb * s.color.rgb;  // COLOR_0 multiplies the base colour
  s.metallic = m.metallic;
  s.roughness = m.roughness;
  s.emission = m.emissive;
  if (HAS_TEXTURES) {
    vec2 uv_base = base_color_uv(m, uvs);
    vec2 uv_mr = slot_uv(m, TEX_SLOT_METALLIC_ROUGHNESS, uvs, m.metallic_roughness_uv_u,
                         m.metallic_roughness_uv_v);
    vec2 uv_emit = slot_uv(m, TEX_SLOT_EMISSIVE, uvs, m.emissive_uv_u, m.emissive_uv_v);
    vec2 uv_normal = slot_uv(m, TEX_SLOT_NORMAL, uvs, m.normal_uv_u, m.normal_uv_v);
    if (m.base_color_tex >= 0) s.base_color *= sample_texture(m.base_color_tex, uv_base).rgb;
    if (m.metallic_roughness_tex >= 0) {
      vec4 mr = sample_texture(m.metallic_roughness_tex, uv_mr);
      s.roughness *= mr.g;
      s.metallic *= mr.b;
    }
    // Compiled only where a material has the texture: the code behind a branch that is false
    // still cost lavapipe ~4 % on the default scene (docs/performance.md).
    if (HAS_EMISSIVE_TEXTURES) {
      if (m.emissive_tex >= 0) s.emission *= sample_texture(m.emissive_tex, uv_emit).rgb;
    }
    if (HAS_NORMAL_TEXTURES && m.normal_tex >= 0) {
      vec4 t4 = bary.x * t.v0.tangent + bary.y * t.v1.tangent + bary.z * t.v2.tangent;
      vec3 tw = mat3(object_to_world) * t4.xyz;
      tw = tw - dot(tw, n) * n;  // Gram-Schmidt against the (flipped) normal
      if (dot(tw, tw) > 1e-20) {
        tw = normalize(tw);
        // The bitangent is the transformed object-space w * cross(n, t): under a mirroring
        // instance (det < 0) the world-space cross product flips, so the sign follows det.
        float det = determinant(mat3(object_to_world));
        float sign_w = (t4.w < 0.0 ? -1.0 : 1.0) * (det < 0.0 ? -1.0 : 1.0);
        vec3 bw = sign_w * cross(n, tw);
        vec3 ts = sample_texture(m.normal_tex, uv_normal).xyz * 2.0 - 1.0;
        ts.xy *= m.normal_scale;
        n = normalize(tw * ts.x + bw * ts.y + n * ts.z);
      }
    }
  }
  s.ns = ensure_normal_consistency(n * side, s.ng, v);
  return s;
}

#endif
