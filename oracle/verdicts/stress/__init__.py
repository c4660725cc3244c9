"""The stiff-and-extreme battery (`vpt stress`): its cases, their procedural scenes, the Vulkan-only
checks and the cases a user's shader directory runs."""
