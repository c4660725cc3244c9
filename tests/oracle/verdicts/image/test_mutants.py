"""The image-level defect catalogue (vulkan_pt/harness/image_mutations.py): every entry applies to
the current shaders and compiles, names only corpus scenes, and together with the shader-level
catalogue covers every shader file; a representative part (one entry per shader file it touches,
marker `catalogue`, run by CI) goes through `vpt validate` and must be caught. `vpt mutants`
runs all of it (figures in docs/validation.md)."""

from __future__ import annotations

import json

import pytest

from oracle.cli.main import main
from oracle.verdicts.image.mutants import run_mutant, scenes_of
from oracle.verdicts.image.validate import SUITE_ALPHA, ValidateOptions, corpus, scene_alpha
from vulkan_pt.harness.image_mutations import IMAGE_MUTATIONS
from vulkan_pt.harness.mutations import MUTATIONS, MutationError, apply, mutated_shader_dir
from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR, compile_shader_set

BY_NAME = {m.name: m for m in IMAGE_MUTATIONS}
# One entry per shader file the image-level catalogue touches, each with its cheapest scene.
REPRESENTATIVE = ("pixel_jitter_centred", "barycentrics_rotated", "uv_of_first_vertex",
                  "anyhit_fixed_coin", "normal_scale_on_z", "camera_rays_mis_weighted",
                  "miss_without_mis", "shadow_miss_blocks", "directional_no_cosine",
                  "env_rotation_inverted", "direction_valid_shading_only",
                  "env_radiance_channels_swapped", "scale_from_rotation",
                  "same_dimensions_every_vertex", "basis_not_orthonormal",
                  "mask_and_blend_swapped")
# shadow_ray.glsl only declares `visible` (each stage defines it): there is no logic to break.
NOTHING_TO_MUTATE = {"include/shadow_ray.glsl"}


def test_catalogue_is_large_and_covers_every_shader_file():
    names = [m.name for m in (*MUTATIONS, *IMAGE_MUTATIONS)]
    assert len(names) == len(set(names)) and len(names) >= 40
    files = {m.file for m in (*MUTATIONS, *IMAGE_MUTATIONS)}
    shaders = {str(p.relative_to(DEFAULT_SHADER_DIR)) for p in DEFAULT_SHADER_DIR.rglob("*")
               if p.is_file() and p.suffix != ".md"}  # the folder READMEs are not shaders
    assert shaders - NOTHING_TO_MUTATE <= files, shaders - NOTHING_TO_MUTATE - files


def test_image_entries_name_corpus_scenes():
    corpus_names = {p.stem for p in corpus()}
    for m in IMAGE_MUTATIONS:
        assert m.caught_by and all(c.startswith("validate:") for c in m.caught_by), m.name
    assert set(scenes_of(IMAGE_MUTATIONS)) <= corpus_names
    assert set(REPRESENTATIVE) <= set(BY_NAME)
    assert {BY_NAME[n].file for n in REPRESENTATIVE} == {m.file for m in IMAGE_MUTATIONS}


@pytest.mark.parametrize("mutation", IMAGE_MUTATIONS, ids=lambda m: m.name)
def test_image_entry_applies_exactly_once(mutation, tmp_path):
    with mutated_shader_dir(mutation) as d:
        with pytest.raises(MutationError, match="exactly once"):
            apply(mutation, d)  # already applied: the find text is gone
        changed = (d / mutation.file).read_text()
    assert changed != (DEFAULT_SHADER_DIR / mutation.file).read_text()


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
    from oracle.verdicts.shader_battery import run_battery
    from vulkan_pt.harness.mutations import BY_NAME as SHADER_MUTATIONS

    clean = run_battery(None, ["sampler"], progress=False)
    assert clean and all(t.passed for t in clean), [t.message for t in clean if not t.passed]
    with mutated_shader_dir(SHADER_MUTATIONS["unit_float_rounds_to_one"]) as d:
        mutant = run_battery(d, ["sampler"], progress=False)
    assert [t.name for t in mutant] == [t.name for t in clean]
    assert any(not t.passed for t in mutant)


def test_the_battery_runs_the_companions_of_one_mutant():
    """Companion mode, as `vpt mutants --level shader --only NAME` uses it: every check the
    entry names rejects it, one result per check."""
    from oracle.verdicts.shader_battery import run_battery
    from vulkan_pt.harness.mutations import BY_NAME as SHADER_MUTATIONS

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

