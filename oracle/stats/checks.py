"""The one result type of every check that is not an image comparison: the shader-level checks
(oracle/shader_checks) and the stress battery's Vulkan-only checks
(oracle/verdicts/stress/checks.py)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class CheckResult:
    name: str
    passed: bool
    summary: str  # one line: the worst case and the bound it was held to
    worst: float = float("nan")  # the check's headline figure (worst error, smallest p...)
    details: dict = field(default_factory=dict)  # figures a reader may want besides the summary
    p_value: float | None = None  # a statistical check's p; None: a deterministic check
    mdb: float | None = None  # an A/B test's relative minimum detectable bias
    invalid: dict[str, int] = field(default_factory=dict)  # NaN / Inf / negative samples seen

    def __str__(self) -> str:
        return f"{self.name}: {'ok' if self.passed else 'FAILED'}: {self.summary}"
