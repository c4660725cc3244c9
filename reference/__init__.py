"""Mitsuba 3 ground truth for the Vulkan path tracer: glTF BRDF plugin, exporter, references."""
