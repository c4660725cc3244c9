// The layout of a path's random dimensions: 0-1 pixel jitter, then DIMS_PER_VERTEX per vertex
// (docs/conventions.md "Path"), and the two accessors the concept includes draw them with.
#ifndef VPT_SAMPLE_DIMS_GLSL
#define VPT_SAMPLE_DIMS_GLSL

const uint DIMS_PER_VERTEX = 8u;
uint vertex_dim(uint depth, uint k) { return 2u + DIMS_PER_VERTEX * depth + k; }
const uint DIM_LOBE = 0u;
const uint DIM_BRDF_U0 = 1u;
const uint DIM_BRDF_U1 = 2u;
const uint DIM_RR = 3u;
const uint DIM_ENV_INDEX = 4u;
const uint DIM_ENV_COIN = 5u;
const uint DIM_ENV_U = 6u;
const uint DIM_ENV_V = 7u;

// This sample's random number of dimension `dim`, in [0, 1) and as 32 bits. Defined by the
// includer: stage_inputs.glsl for the ray-tracing stages, the test kernels' shims for them.
float rand_dim(uint dim);
uint rand_dim_u32(uint dim);

#endif
