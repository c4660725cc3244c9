"""The engine seam: the one contract every renderer implements and only the oracle consumes.

Which scenes an engine supports, independent replicates of a scene at a budget with given seeds,
and, optionally, the shader-level hooks it offers (engines.contract); the replicate-result type
and the replicate seeds (engines.replicates); the registry that finds engines by name through the
Python entry points ``vpt.engines`` (engines.registry); and the file engine, replicates any
renderer wrote as EXR files (engines.files). It sits above the scene model and below both
renderers and the oracle: it imports the scene package and the utilities, nothing else of the
project (docs/engines.md).
"""
