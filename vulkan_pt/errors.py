"""Errors of the Vulkan side that are not bad input (that is scenes.errors.InputError)."""

from __future__ import annotations


class DeviceError(Exception):
    """No usable Vulkan device (e.g. --device gpu without a ray-tracing GPU, lavapipe without
    ray tracing, a missing validation layer). The CLI prints it and exits with code 3."""
