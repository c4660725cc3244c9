"""The shader-level battery run on a user's shader directory: the statistical tests of
tests/vulkan_pt/shader_stats (chi-square grid, pointwise pdf and weight, normalisation, albedo
against the Mitsuba plugin, MIS, alias table, sampler), executed by pytest with
``$VPT_SHADER_DIR`` pointing at the directory — the very code CI runs, not a second copy.

Without ``rejects`` in the selection it runs the checks on the shaders; with it, the catalogue's
companions (each passes when its check rejects the mutant it names).
"""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SHADER_TESTS = REPO / "tests" / "vulkan_pt" / "shader_stats"
SHADER_DIR_ENV = "VPT_SHADER_DIR"


@dataclass
class TestOutcome:
    name: str  # pytest's test id within the module, e.g. test_chi2[diffuse]
    module: str
    passed: bool
    seconds: float
    message: str


def run_battery(shader_dir: Path | None, selection: str, junit: Path,
                timeout: float = 3600.0) -> list[TestOutcome]:
    """Runs the shader tests matching ``selection`` (a pytest -k expression)."""
    if not SHADER_TESTS.is_dir():
        raise FileNotFoundError(f"{SHADER_TESTS}: the shader battery runs from a checkout")
    env = dict(os.environ)
    if shader_dir is not None:
        env[SHADER_DIR_ENV] = str(Path(shader_dir).resolve())
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(SHADER_TESTS),
           "-k", selection, f"--junitxml={junit}", "-o", "junit_family=xunit1"]
    subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout)
    return parse_junit(junit)


def parse_junit(path: Path) -> list[TestOutcome]:
    root = ET.parse(path).getroot()
    out = []
    for case in root.iter("testcase"):
        bad = case.find("failure") if case.find("failure") is not None else case.find("error")
        skipped = case.find("skipped") is not None
        out.append(TestOutcome(
            name=case.get("name", ""),
            module=case.get("classname", "").rsplit(".", 1)[-1],
            passed=bad is None and not skipped,
            seconds=float(case.get("time", 0.0)),
            message="skipped" if skipped else (bad.get("message", "") if bad is not None else ""),
        ))
    return out
