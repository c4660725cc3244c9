"""`vpt mutants` over the image-level catalogue (oracle/catalogues/vpt_images.py): its
representative part (one entry per shader file it touches, marker `catalogue`, run by CI) goes
through `vpt validate` and must be caught; the command's table and JSON; the shader battery on a
user's directory and on one mutant's companions. `vpt mutants` runs all of it (figures in
docs/validation.md)."""

from __future__ import annotations

import json

import pytest

from oracle.catalogues.vpt_images import BY_NAME, REPRESENTATIVE
from oracle.catalogues.vpt_shaders import mutated_shader_dir
from oracle.cli.main import main
from oracle.verdicts.image.mutants import run_mutant
from oracle.verdicts.image.validate import SUITE_ALPHA, ValidateOptions, corpus, scene_alpha
from vulkan_pt.shader_compiler import compile_shader_set


@pytest.fixture(scope="module")
def ctx():
    from vulkan_pt.renderer import open_context

    return open_context("lavapipe")


@pytest.mark.catalogue
@pytest.mark.parametrize("name", REPRESENTATIVE)
def test_representative_entry_is_caught_by_validate(name, ctx, verdict_reference_cache,
                                                    monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(verdict_reference_cache))
    m = BY_NAME[name]
    with mutated_shader_dir(m) as d:
        compile_shader_set(d)  # compiles: a defect, not a syntax error
    alpha = scene_alpha(SUITE_ALPHA, len(corpus()))
    result = run_mutant(m, alpha, ValidateOptions(), ctx)
    print(f"{name}: caught by {result.caught_by}, p = {result.p_value:.3g}, "
          f"{result.seconds:.1f} s")
    assert result.caught_by is not None, f"{name} passed validate on {result.tried}"


def test_vpt_mutants_prints_a_table(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "cache"))
    js = tmp_path / "mutants.json"
    code = main(["mutants", "--level", "image", "--only", "camera_rays_mis_weighted",
                 "--json", str(js)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "camera_rays_mis_weighted" in out and "1 of 1 defects caught" in out
    row = json.loads(js.read_text())["mutants"][0]
    assert row["caught_by"].startswith("validate:") and row["p_value"] < 1e-3
    assert json.loads(js.read_text())["clean"]["image"] == {"rosetta_env_ramp": True,
                                                            "default": True}



def test_the_shader_battery_runs_on_a_users_directory():
    """`vpt validate --shader-dir` runs the registry's checks on the directory given: the
    sampler group passes on the built-in shaders and rejects a mutant of random.glsl."""
    from oracle.catalogues.vpt_shaders import BY_NAME as SHADER_MUTATIONS
    from oracle.verdicts.shader_battery import run_battery

    clean = run_battery(None, ["sampler"], progress=False)
    assert clean and all(t.passed for t in clean), [t.message for t in clean if not t.passed]
    with mutated_shader_dir(SHADER_MUTATIONS["unit_float_rounds_to_one"]) as d:
        mutant = run_battery(d, ["sampler"], progress=False)
    assert [t.name for t in mutant] == [t.name for t in clean]
    assert any(not t.passed for t in mutant)


def test_the_battery_runs_the_companions_of_one_mutant():
    """Companion mode, as `vpt mutants --level shader --only NAME` uses it: every check the
    entry names rejects it, one result per check."""
    from oracle.catalogues.vpt_shaders import BY_NAME as SHADER_MUTATIONS
    from oracle.verdicts.shader_battery import run_battery

    m = SHADER_MUTATIONS["unit_float_rounds_to_one"]
    res = run_battery(None, companions=True, mutations=[m.name], progress=False)
    assert [r.name for r in res] == [f"{c}_rejects[{m.name}]" for c in m.caught_by]
    assert all(r.passed and r.mutant == m.name for r in res), [r.message for r in res]


def test_vpt_mutants_shader_level_of_one_entry(tmp_path, capsys):
    js = tmp_path / "mutants.json"
    code = main(["mutants", "--level", "shader", "--only", "unit_float_rounds_to_one",
                 "--json", str(js)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "1 of 1 defects caught" in out
    doc = json.loads(js.read_text())
    assert doc["clean"]["shader"] is True
    assert doc["mutants"][0]["caught_by"] == "sampler::sampler_range_rejects"

