"""Reproducible scene corpus: a glTF writer, procedural meshes and env maps, and the generator."""
