"""`vpt stress`: the catalogue's shape, the checks failing where they must, and the
representative part of the battery (marker ``stress``, run by CI) passing on the real pass."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from oracle.catalogues.mutation import Mutation
from oracle.catalogues.vpt_shaders import mutated_shader_dir
from oracle.cli.main import main
from oracle.stats.levels import LEVELS
from oracle.verdicts.stress.battery import (
    JUDGES,
    EnergyCheck,
    energy_test,
    per_test_alpha,
    run_case,
)
from oracle.verdicts.stress.cases import CASES, by_name

GROUPS = {"material", "geometry", "environment", "scale", "accumulation", "path"}


def test_the_catalogue_covers_every_group_of_the_issue() -> None:
    assert {c.group for c in CASES} == GROUPS
    assert len({c.name for c in CASES}) == len(CASES)
    for c in CASES:
        assert c.judged_by and set(c.judged_by) <= set(JUDGES), c.name
        assert ("energy" in c.judged_by) == (c.energy is not None), c.name
        assert ("vulkan_only" in c.judged_by) == (c.check is not None), c.name
        if "vulkan_only" in c.judged_by:
            assert c.reason, f"{c.name}: a Vulkan-only case says why Mitsuba cannot judge it"
        if c.energy is not None and c.energy.tolerance > 0:
            assert c.energy.why, f"{c.name}: a tolerance says why"
    # every group has a representative in the CI part, and it has a power demonstration
    assert {c.group for c in CASES if c.quick} == GROUPS
    assert any(c.quick and c.expected_failure for c in CASES)


def _replicates(mean: float, sd: float, k: int = 16, seed: int = 3) -> SimpleNamespace:
    rng = np.random.default_rng(seed)
    return SimpleNamespace(images=mean + sd * rng.standard_normal((k, 4, 4, 3)))


def test_an_energy_check_fails_on_a_wrong_expectation() -> None:
    alpha = 1e-4
    data = _replicates(1.0, 0.01)
    assert energy_test(EnergyCheck(1.0, 0.0, "exact"), data, None, alpha)["passed"]
    # the replicates' image mean has se 0.01 / sqrt(16 * 48): 0.5 % is ~70 se away
    wrong = energy_test(EnergyCheck(1.005, 0.0, "wrong on purpose"), data, None, alpha)
    assert not wrong["passed"] and wrong["error"] > wrong["bound"]
    # an upper bound fails only from above
    assert energy_test(EnergyCheck(1.1, 0.0, "bound", kind="at_most"), data, None,
                       alpha)["passed"]
    assert not energy_test(EnergyCheck(0.99, 0.0, "bound", kind="at_most"), data, None,
                           alpha)["passed"]


def test_levels_are_a_sidak_share_of_the_battery() -> None:
    level = LEVELS["stress"].alpha
    alpha = per_test_alpha(level, list(CASES))
    n = sum(c.tests() for c in CASES)
    assert 1 - (1 - alpha) ** n == pytest.approx(level, rel=1e-9)


def test_list_prints_every_case(capsys) -> None:
    assert main(["stress", "--list"]) == 0
    out = capsys.readouterr().out
    assert all(c.name in out for c in CASES)


# ---- on the pass itself ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def context():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


NON_FINITE = Mutation(
    "radiance_sqrt_negative", "reference_view.rgen", "L += throughput * path.radiance;",
    "L += throughput * path.radiance + vec3(sqrt(-1.0 - path.radiance.x));",
    "every sample adds the square root of a negative number: NaN", ("stress",))
RR_NOT_REWEIGHTED = Mutation(
    "rr_survivor_not_reweighted", "reference_view.rgen", "      throughput /= survive;\n", "",
    "roulette survivors are not divided by their survival probability", ("stress",))


@pytest.mark.stress
def test_a_stress_case_fails_on_nan_samples(context, tmp_path: Path) -> None:
    """The NaN / Inf counts come from the shader: a mutant whose samples are NaN fails the case
    on its counts (the samples themselves are zeroed in the average)."""
    case = by_name()["zero_normals_tangents"]
    with mutated_shader_dir(NON_FINITE) as shaders:
        out = run_case(case, tmp_path, 1e-4, context, shader_dir=shaders)
    assert not out.passed
    assert out.nan + out.inf > 0
    assert any("NaN" in f for f in out.failures)


@pytest.mark.stress
def test_a_stress_case_fails_on_a_roulette_bias(context, tmp_path: Path) -> None:
    """Survivors not reweighted: the 64-bounce case sees the missing energy."""
    case = by_name()["max_bounces_64"]
    with mutated_shader_dir(RR_NOT_REWEIGHTED) as shaders:
        out = run_case(case, tmp_path, 1e-4, context, shader_dir=shaders)
    assert not out.passed
    assert out.p_values["agreement"] <= 1e-4


@pytest.mark.stress
def test_the_representative_battery_passes(tmp_path: Path, capsys) -> None:
    """`vpt stress --quick`: every case of the CI part passes (expected failures detected),
    and the JSON says so case by case."""
    path = tmp_path / "stress.json"
    code = main(["stress", "--quick", "--json", str(path), "-o", str(tmp_path / "work")])
    report = json.loads(path.read_text())
    failed = [c["name"] for c in report["cases"] if not c["passed"]]
    assert code == 0 and not failed, capsys.readouterr().out
    quick = [c.name for c in CASES if c.quick]
    assert [c["name"] for c in report["cases"]] == quick
    for c in report["cases"]:
        assert c["nan"] == c["inf"] == c["negative"] == 0
        assert c["detected"] is (True if c["expected_failure"] else None)
        assert set(c["p_values"]) <= {"agreement", "vulkan_only"}
    assert report["test_alpha"] < report["battery_alpha"]


def test_zero_length_normals_are_repaired_with_a_warning(tmp_path: Path) -> None:
    """Found by the battery: triangles whose three normals are zero shaded black on both
    renderers without a NaN sample. The loader gives such vertices the area-weighted normal."""
    from oracle.verdicts.stress.battery import write_case_scene
    from scenes import load_scene

    path = write_case_scene(by_name()["zero_normals_tangents"], tmp_path)
    with pytest.warns(UserWarning, match="zero-length NORMAL"):
        scene, _ = load_scene(path)
    lengths = np.linalg.norm(scene.meshes[0].normals, axis=1)
    assert np.allclose(lengths, 1.0, atol=1e-6)
