"""Shader-level verdicts: the path tracer's GLSL run in compute kernels, tested statistically."""
