"""Benchmarks: the Vulkan pass against Mitsuba, its traversal limit, one-time costs."""
