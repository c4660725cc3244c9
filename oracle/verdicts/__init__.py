"""Verdicts, one subpackage per concept: the image verdict (validate, calibrate, mutants, the
cross-device check, coverage), the stress battery, the loader checks, the fail-fast order and
convergence; beside them the shader-level battery run on a shader directory."""
