#version 460
#extension GL_GOOGLE_include_directive : require
// BRDF lobes of include/brdf.glsl on arrays: sampling (combined or one lobe) and evaluation.
#include "include/brdf.glsl"
#include "kernel_common.glsl"

const uint OP_SAMPLE = 0u;           // brdf_sample: the path tracer's multi-lobe sampler
const uint OP_SAMPLE_SPECULAR = 1u;  // the specular lobe alone
const uint OP_SAMPLE_DIFFUSE = 2u;   // the diffuse lobe alone
const uint OP_EVAL = 3u;             // f, the combined and per-lobe pdfs, p_spec

struct BrdfIn {
  vec4 base_metallic;  // glTF base colour (rgb), metallic
  vec4 wo_roughness;   // wo in the local frame (normal +Z), glTF roughness
  vec4 x;              // sample ops: (u_lobe, u0, u1, -); OP_EVAL: (wi, -)
};

struct BrdfOut {
  vec4 a;  // sample ops: (wi, pdf); OP_EVAL: (pdf, pdf_specular, pdf_diffuse, p_spec)
  vec4 b;  // sample ops: (weight, valid + 2 specular); OP_EVAL: (f, -)
};

layout(set = 0, binding = 0, std430) readonly buffer Inputs { BrdfIn inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { BrdfOut outputs[]; };
layout(push_constant) uniform Push {
  uint n;
  uint op;
} pc;

void main() {
  uint i = thread_index();
  if (i >= pc.n) return;
  BrdfIn x = inputs[i];
  BrdfParams p = brdf_params(x.base_metallic.rgb, x.base_metallic.a, x.wo_roughness.w);
  vec3 wo = x.wo_roughness.xyz;
  BrdfOut o;
  if (pc.op == OP_SAMPLE) {
    BrdfSample s = brdf_sample(p, wo, x.x.x, x.x.yz);
    o.a = vec4(s.wi, s.pdf);
    o.b = vec4(s.weight, float(s.valid) + 2.0 * float(s.specular));
  } else if (pc.op == OP_SAMPLE_SPECULAR) {
    vec3 wi = specular_sample(p.alpha, wo, x.x.yz);
    float pdf = specular_pdf(p.alpha, wo, wi);
    bool valid = wo.z > 0.0 && wi.z > 0.0 && pdf > 0.0;
    o.a = vec4(wi, pdf);
    o.b = vec4(0.0, 0.0, 0.0, float(valid) + 2.0);
  } else if (pc.op == OP_SAMPLE_DIFFUSE) {
    vec3 wi = diffuse_sample(x.x.yz);
    float pdf = diffuse_pdf(wi);
    bool valid = wo.z > 0.0 && pdf > 0.0;
    o.a = vec4(wi, pdf);
    o.b = vec4(0.0, 0.0, 0.0, float(valid));
  } else {
    vec3 wi = x.x.xyz;
    o.a = vec4(brdf_pdf(p, wo, wi), specular_pdf(p.alpha, wo, wi), diffuse_pdf(wi),
               specular_probability(p, wo));
    o.b = vec4(brdf_eval(p, wo, wi), 0.0);
  }
  outputs[i] = o;
}
