"""The table of false-alarm levels (oracle/stats/levels.py) is the single source: every consumer —
verdict constants, dataclass and function defaults, command-line defaults, the shader registry's
labels — holds its family's entry, no module of the oracle writes a level as a number, no test
spells a scene's share with a literal, and docs/validation.md lists the table as it is. Each
check has a companion that plants a divergence and sees it reported."""

from __future__ import annotations

import argparse
import ast
import inspect
import re
from collections.abc import Callable
from types import ModuleType

import pytest

from oracle.cli import calibrate as calibrate_cli
from oracle.cli import chi2 as chi2_cli
from oracle.cli import stress as stress_cli
from oracle.cli import validate as validate_cli
from oracle.shader_checks import brdf_checks, env_checks, sampler_checks
from oracle.shader_checks.chi2_grid import GridConfig
from oracle.shader_checks.registry import CHECKS
from oracle.shader_checks.session import env_level
from oracle.stats.levels import LEVELS
from oracle.verdicts.image import validate
from oracle.verdicts.loader import rosetta
from oracle.verdicts.stress import battery, shader_cases
from tests.helpers.paths import REPO


def _cli_default(module: ModuleType, command: str, dest: str) -> float:
    """The default of one option of one command, from that command's own parser."""
    sub = argparse.ArgumentParser().add_subparsers()
    module.register(sub)
    return sub.choices[command].get_default(dest)


def _param_default(function: Callable, name: str) -> float:
    return inspect.signature(function).parameters[name].default


def _registry(*names: str) -> list[tuple[str, Callable[[], float | None]]]:
    return [(f"registry {n}", lambda n=n: CHECKS[n].alpha) for n in names]


# family -> (where, the value that consumer uses now), read at call time so that a changed
# consumer shows.
CONSUMERS: dict[str, list[tuple[str, Callable[[], float | None]]]] = {
    "image": [
        ("validate.SUITE_ALPHA", lambda: validate.SUITE_ALPHA),
        ("ValidateOptions().alpha", lambda: validate.ValidateOptions().alpha),
        ("vpt validate --alpha", lambda: _cli_default(validate_cli, "validate", "alpha")),
        ("vpt calibrate --alpha", lambda: _cli_default(calibrate_cli, "calibrate", "alpha")),
    ],
    "rosetta": [
        ("rosetta.per_test_alpha(set_alpha)",
         lambda: _param_default(rosetta.per_test_alpha, "set_alpha")),
    ],
    "stress": [
        ("battery.BATTERY_ALPHA", lambda: battery.BATTERY_ALPHA),
        ("vpt stress --alpha", lambda: _cli_default(stress_cli, "stress", "alpha")),
        ("run_shader_cases(battery_alpha)",
         lambda: _param_default(shader_cases.run_shader_cases, "battery_alpha")),
    ],
    "chi2_grid": [
        ("GridConfig().alpha", lambda: GridConfig().alpha),
        ("vpt chi2 --alpha", lambda: _cli_default(chi2_cli, "chi2", "alpha")),
        *_registry("chi2_diffuse", "chi2_specular", "chi2_combined"),
    ],
    "brdf_albedo": [
        ("albedo_mc(alpha)", lambda: _param_default(brdf_checks.albedo_mc, "alpha")),
        *_registry("albedo_mc", "albedo_mitsuba"),
    ],
    "env": [
        # env_level() is the per-map share: undone, it is the family level
        ("env_level() over the maps",
         lambda: 1 - (1 - env_level()) ** len(env_checks.sampling_maps())),
        *_registry("env_chi2_texel", "env_chi2_direction", "env_huge_chi2_texel"),
    ],
    "sampler": [
        ("uniformity_pixels(alpha)",
         lambda: _param_default(sampler_checks.uniformity_pixels, "alpha")),
        ("uniformity_frames(alpha)",
         lambda: _param_default(sampler_checks.uniformity_frames, "alpha")),
        *_registry("sampler_uniformity_pixels", "sampler_uniformity_frames",
                   "sampler_renderer_sequence"),
    ],
    "calibration_ks": [
        ("vpt calibrate --ks-level",
         lambda: _cli_default(calibrate_cli, "calibrate", "ks_level")),
    ],
}


def mismatches() -> list[str]:
    """Each consumer whose value is not its family's entry in the table."""
    return [f"{family}: {where} = {get()} (table {LEVELS[family].alpha})"
            for family, consumers in CONSUMERS.items() for where, get in consumers
            if get() != pytest.approx(LEVELS[family].alpha, rel=1e-12)]


def test_the_table_is_well_formed():
    for family, row in LEVELS.items():
        assert row.family == family and 0 < row.alpha < 1
        assert row.split and row.description
        assert "\n" not in row.split + row.description  # `vpt levels` prints one line each


def test_every_consumer_holds_its_familys_entry():
    assert mismatches() == []


def test_every_family_has_a_consumer_and_every_consumer_a_family():
    assert set(CONSUMERS) == set(LEVELS)


def test_a_consumer_off_the_table_is_reported(monkeypatch):
    """The companion: a consumer given another level than the table's shows as a mismatch."""
    monkeypatch.setattr(battery, "BATTERY_ALPHA", 2e-3)
    assert mismatches() == ["stress: battery.BATTERY_ALPHA = 0.002 (table 0.001)"]


# -- no level written as a number outside the table ---------------------------------------------
NAME = re.compile(r"alpha|level", re.IGNORECASE)


def _number(node: ast.AST | None) -> float | None:
    """The value of a numeric literal (1e-3, 1 / 200, -0.01); None for anything else."""
    if node is None:
        return None
    try:
        value = ast.literal_eval(node)
    except ValueError:
        if isinstance(node, ast.BinOp):  # 1 / 200: literal_eval refuses division
            left, right = _number(node.left), _number(node.right)
            if left is not None and right and isinstance(node.op, ast.Div):
                return left / right
        return None
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def literal_levels(source: str) -> list[str]:
    """Where ``source`` binds a false-alarm level to a number: a constant, default or keyword
    named like a level (alpha, level), valued in (0, 0.5). Confidence levels (0.95) are not
    false-alarm levels, and a roughness ``alpha`` is never a literal in the oracle."""
    found: list[tuple[int, str, float | None]] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            found += [(node.lineno, t.id, _number(node.value)) for t in targets
                      if isinstance(t, ast.Name)]
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            args = node.args
            positional = [*args.posonlyargs, *args.args]
            pairs = [*zip(positional[len(positional) - len(args.defaults):], args.defaults,
                          strict=True),
                     *((a, d) for a, d in zip(args.kwonlyargs, args.kw_defaults, strict=True)
                       if d is not None)]
            found += [(node.lineno, a.arg, _number(d)) for a, d in pairs]
        elif isinstance(node, ast.Call):
            found += [(node.lineno, k.arg, _number(k.value)) for k in node.keywords if k.arg]
    return [f"line {line}: {name} = {value:g}" for line, name, value in found
            if NAME.search(name) and value is not None and 0 < value < 0.5]


TABLE = REPO / "oracle" / "stats" / "levels.py"


def test_no_oracle_module_writes_a_level_as_a_number():
    found = {str(p.relative_to(REPO)): hits for p in sorted((REPO / "oracle").rglob("*.py"))
             if p != TABLE and (hits := literal_levels(p.read_text()))}
    assert found == {}


def test_the_literal_scan_can_fail():
    """The companion: levels planted as a constant, a default and a keyword are all found."""
    planted = ("KS_LEVEL = 1e-3\nSUITE_TARGET_ALPHA = 1 / 200\nCI_LEVEL = 0.95\n"
               "def f(x, alpha: float = 0.01, *, level=2e-5): return g(alpha=1e-4)\n")
    assert literal_levels(planted) == [
        "line 1: KS_LEVEL = 0.001", "line 2: SUITE_TARGET_ALPHA = 0.005",
        "line 4: alpha = 0.01", "line 4: level = 2e-05", "line 4: alpha = 0.0001"]


def literal_scene_shares(source: str) -> list[int]:
    """Lines where ``scene_alpha`` is called with a number: a level or a corpus size written
    out instead of read from the table and from the corpus."""
    return [node.lineno for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "scene_alpha"
            and any(_number(a) is not None for a in node.args)]


def test_no_test_writes_a_scenes_share_as_numbers():
    found = {str(p.relative_to(REPO)): lines for p in sorted((REPO / "tests").rglob("*.py"))
             if (lines := literal_scene_shares(p.read_text()))}
    assert found == {}


def test_the_scene_share_scan_can_fail():
    """The companion: the old spelling, a level and a corpus size written out, is found."""
    planted = "ALPHA = scene_alpha(1e-3, 19)\nOK = scene_alpha(LEVEL, len(corpus()))\n"
    assert literal_scene_shares(planted) == [1]


# -- docs/validation.md shows the table as it is ------------------------------------------------
def documented_levels(text: str) -> dict[str, float]:
    """Family -> level of the rows of the section "The levels, in one table"."""
    section = text.split("## The levels, in one table", 1)[1].split("\n## ", 1)[0]
    return {m[1]: float(m[2]) for m in re.finditer(r"^\| `(\w+)` \| ([0-9.e-]+) \|", section,
                                                    re.MULTILINE)}


def test_the_documented_table_is_the_table():
    text = (REPO / "docs" / "validation.md").read_text()
    assert documented_levels(text) == {f: row.alpha for f, row in LEVELS.items()}


def test_a_stale_documented_table_is_seen():
    """The companion: a row whose level differs from the table's does not compare equal."""
    text = (REPO / "docs" / "validation.md").read_text().replace("| `stress` | 0.001 |",
                                                                 "| `stress` | 0.002 |")
    assert documented_levels(text) != {f: row.alpha for f, row in LEVELS.items()}

