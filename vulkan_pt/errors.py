"""User-facing errors: a message that names the file and the problem, and exit code 2."""

from __future__ import annotations

from pathlib import Path

EXIT_BAD_INPUT = 2
EXIT_NO_DEVICE = 3


class InputError(Exception):
    """Bad input (scene, texture, env map, option). The CLI prints it and exits with code 2."""

    def __init__(self, path: Path | str | None, problem: str) -> None:
        self.path = Path(path) if path is not None else None
        self.problem = problem
        super().__init__(f"{self.path}: {problem}" if self.path is not None else problem)


class DeviceError(Exception):
    """No usable Vulkan device (e.g. --device gpu without a ray-tracing GPU, lavapipe without
    ray tracing, a missing validation layer). The CLI prints it and exits with code 3."""
