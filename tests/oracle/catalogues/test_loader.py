"""The loader defect catalogue (oracle/catalogues/loader.py): every entry applies to the current
loader exactly once and names existing checks; a representative part (marker `catalogue`, run by
CI) is caught in a subprocess that imports the mutated copy. `vpt mutants --level loader` runs
all of it (figures in docs/gltf-features.md)."""

from __future__ import annotations

from pathlib import Path

import pytest

import scenes
from oracle.catalogues.loader import BY_NAME, LOADER_MUTATIONS, REPRESENTATIVE, mutated_scenes
from oracle.catalogues.mutation import MutationError, apply
from oracle.verdicts.image.mutants import run_loader_mutant
from oracle.verdicts.loader.checks import CHECKS

SCENES = Path(scenes.__file__).resolve().parent
# The kinds of shared-loader defect the catalogue must hold (node TRS order, texture-transform
# order and texCoord, alpha-cutoff default, ...), each an entry of it.
ISSUE_KINDS = ("node_trs_as_tsr", "texture_transform_tsr", "texcoord_override_ignored",
               "mask_default_cutoff_quarter", "texture_offset_dropped",
               "emissive_strength_ignored", "metallic_roughness_texture_srgb",
               "u8_normalized_by_256", "double_sided_default_true")


def test_catalogue_is_large_names_its_checks_and_has_the_issues_kinds():
    names = [m.name for m in LOADER_MUTATIONS]
    assert len(names) == len(set(names)) >= 15
    assert set(ISSUE_KINDS) <= set(names)
    for m in LOADER_MUTATIONS:
        assert m.caught_by and set(m.caught_by) <= set(CHECKS), m.name
    assert set(REPRESENTATIVE) <= set(BY_NAME)
    assert {BY_NAME[n].file for n in REPRESENTATIVE} == {m.file for m in LOADER_MUTATIONS}


@pytest.mark.parametrize("mutation", LOADER_MUTATIONS, ids=lambda m: m.name)
def test_entry_applies_exactly_once(mutation):
    with mutated_scenes(mutation) as parent:
        with pytest.raises(MutationError, match="exactly once"):
            apply(mutation, parent / "scenes")  # already applied: the find text is gone
        changed = (parent / "scenes" / mutation.file).read_text()
    assert changed != (SCENES / mutation.file).read_text()


@pytest.mark.catalogue
@pytest.mark.parametrize("name", REPRESENTATIVE)
def test_representative_entry_is_caught(name):
    result = run_loader_mutant(BY_NAME[name])
    print(f"{name}: caught by {result.caught_by}, {result.seconds:.1f} s")
    assert result.caught_by is not None, result.tried
