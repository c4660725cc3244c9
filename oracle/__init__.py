"""The verdict layer: statistics core, shader-level and image-level verdicts, the CLI."""
