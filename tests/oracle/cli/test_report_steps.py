"""The quick subset of `vpt report` (oracle/cli/report_steps.py) is what it says it is: every step
at both sizes, scenes that exist with a validate budget, the stress cases real and the cheapest
per group of the battery's groups, the chi-square filter selecting the points it names, and
arguments every step's own parser accepts."""

from __future__ import annotations

import argparse

import pytest

from oracle.cli import calibrate, checks, chi2, converge, mutants, stress, validate
from oracle.cli.report_steps import FULL, QUICK, QUICK_STRESS, STEPS, size
from oracle.shader_checks.chi2_grid import full_grid, select
from oracle.verdicts.image.validate import SCENES_DIR
from oracle.verdicts.stress.cases import CASES
from scenes import load_scene

COMMANDS = {"validate": validate, "converge": converge, "calibrate": calibrate, "chi2": chi2,
            "checks": checks, "stress": stress, "mutants": mutants}


def test_both_sizes_name_every_step_with_a_summary():
    for s in (QUICK, FULL):
        assert set(s.steps) == set(STEPS)
        assert all(step.summary for step in s.steps.values())
    assert size(True) is QUICK and size(False) is FULL
    assert FULL.scenes is None  # the full record: the whole validate corpus


def test_quick_scenes_exist_with_a_validate_budget():
    for name in QUICK.scenes:
        _, manifest = load_scene(SCENES_DIR / f"{name}.json")
        assert manifest is not None and manifest.validate is not None, name


def test_quick_stress_cases_cover_every_group_and_way_of_judging():
    by_name = {c.name: c for c in CASES}
    assert set(QUICK_STRESS) <= set(by_name)
    chosen = [by_name[n] for n in QUICK_STRESS]
    assert {c.group for c in chosen} == {c.group for c in CASES}
    assert {j for c in chosen for j in c.judged_by} == {j for c in CASES for j in c.judged_by}
    assert any(c.expected_failure for c in chosen)  # a power demonstration stays in


def test_quick_chi2_selects_both_single_lobes_and_one_combined_material():
    args = dict(zip(QUICK.steps["chi2"].args[::2], QUICK.steps["chi2"].args[1::2], strict=True))
    points = select(full_grid(), metallic=float(args["--metallic"]), colour=args["--colour"])
    assert len(points) == 65
    assert {p.lobe for p in points} == {"diffuse", "specular", "combined"}
    assert {(p.metallic, p.colour) for p in points if p.lobe == "combined"} == {(0.0, "orange")}
    assert str(len(points)) in QUICK.steps["chi2"].summary


@pytest.mark.parametrize("report_size", [QUICK, FULL], ids=lambda s: s.name)
@pytest.mark.parametrize("step", STEPS)
def test_every_step_parser_accepts_its_arguments(report_size, step):
    parser = argparse.ArgumentParser(prog="vpt")
    COMMANDS[step].register(parser.add_subparsers(dest="command", required=True))
    scene = [] if step in ("chi2", "checks", "stress", "mutants") else ["scenes/x.json"]
    parser.parse_args([step, *scene, *report_size.steps[step].args])
