"""Test machinery: how the oracle reaches into the subject (compute kernels over the real GLSL
includes). Not part of the renderer; the defects planted in it are the oracle's
(oracle/catalogues/)."""
