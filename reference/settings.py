"""RenderSettings lives with the scene model (one settings type for both renderers)."""

from __future__ import annotations

from vulkan_pt.scene.settings import RenderSettings

__all__ = ["RenderSettings"]
