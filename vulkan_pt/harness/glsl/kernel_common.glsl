// Shared by the compute kernels of the shader-level tests (not by the path tracer).
#ifndef VPT_KERNEL_COMMON_GLSL
#define VPT_KERNEL_COMMON_GLSL

layout(local_size_x = 64) in;

// Dispatches wider than 65535 groups spread over rows of groups (the harness picks the shape).
uint thread_index() {
  return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u;
}

#endif
