"""Helpers of the shader-level tests: run a registry check and assert it passes; parametrise a
companion over the mutations that name each check and assert the check rejects each."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from oracle.catalogues.vpt_shaders import caught_by
from oracle.shader_checks.mitsuba_albedo import PluginUnavailableError
from oracle.shader_checks.registry import CHECKS, COMPANION_IDS
from oracle.shader_checks.session import ShaderSession
from oracle.stats.checks import CheckResult


def run(session: ShaderSession, name: str, reject: bool = False) -> CheckResult:
    """The registry check ``name`` (its companion run with ``reject``); a missing Mitsuba
    plugin skips."""
    check = CHECKS[name]
    try:
        res = check.reject(session) if reject else check.run(session)
    except PluginUnavailableError as e:
        pytest.skip(str(e))
    print(res)
    return res


def passes(session: ShaderSession, name: str) -> None:
    res = run(session, name)
    assert res.passed, str(res)


def rejects(ctx: Any, mutant: Path, name: str) -> None:
    """The companion of ``name`` fails on the mutant's shaders."""
    res = run(ShaderSession(ctx, mutant), name, reject=True)
    assert not res.passed, f"{name} accepted the mutant: {res}"


def companions(*checks: str):
    """Parametrise a companion test over (check, mutation): every mutation of the catalogue
    that names one of ``checks``, which that check must reject."""
    pairs = []
    for check in checks:
        assert check in COMPANION_IDS, check
        cases = caught_by(check)
        assert cases, f"no mutation in the catalogue names {check}"
        pairs += [(check, m) for m in cases]
    return pytest.mark.parametrize(("check", "mutation"), pairs,
                                   ids=[f"{c}-{m.name}" for c, m in pairs])
