"""Test machinery: how the oracle reaches into the subject (compute kernels over the real GLSL
includes, the mutation catalogue). Not part of the renderer."""
