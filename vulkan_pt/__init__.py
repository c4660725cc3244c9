"""Vulkan ray-tracing reference-view path tracer, run headless on lavapipe (or a GPU).

The compiled host lives in ``vulkan_pt._core``; it is imported lazily by the modules that need it,
so the scene loader and the tools work without a Vulkan device.
"""

__version__ = "0.1.0"
