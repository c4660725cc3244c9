"""The result type the shader-level checks share."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class CheckResult:
    name: str
    passed: bool
    summary: str  # one line: the worst case and the bound it was held to
    worst: float = float("nan")  # the check's headline figure (worst error, smallest p...)
    details: dict = field(default_factory=dict)

    def __str__(self) -> str:
        return f"{self.name}: {'ok' if self.passed else 'FAILED'}: {self.summary}"
