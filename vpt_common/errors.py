"""Bad input: a message that names the file and the problem (the CLI exits with code 2)."""

from __future__ import annotations

from pathlib import Path


class InputError(Exception):
    """Bad input (scene, texture, env map, option, an output that cannot be written). The CLI
    prints it and exits with code 2."""

    def __init__(self, path: Path | str | None, problem: str) -> None:
        self.path = Path(path) if path is not None else None
        self.problem = problem
        super().__init__(f"{self.path}: {problem}" if self.path is not None else problem)
