"""The image-level catalogue (oracle/catalogues/vpt_images.py, with vpt_lights): every entry
applies to the current shaders exactly once and names only corpus scenes, its representative
part touches every file the catalogue does, and together with the shader-level catalogue it
covers every shader file. That the entries are caught is tests/oracle/verdicts/image/
test_mutants.py's (through `vpt validate`)."""

from __future__ import annotations

import pytest

from oracle.catalogues.mutation import MutationError, apply
from oracle.catalogues.vpt_images import BY_NAME, IMAGE_MUTATIONS, REPRESENTATIVE
from oracle.catalogues.vpt_lights import LIGHT_MUTATIONS
from oracle.catalogues.vpt_shaders import MUTATIONS, mutated_shader_dir
from oracle.verdicts.image.mutants import scenes_of
from oracle.verdicts.image.validate import corpus
from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR

# shadow_ray.glsl only declares `visible` (each stage defines it): there is no logic to break.
NOTHING_TO_MUTATE = {"include/shadow_ray.glsl"}


def test_catalogue_is_large_and_covers_every_shader_file():
    names = [m.name for m in (*MUTATIONS, *IMAGE_MUTATIONS)]
    assert len(names) == len(set(names)) and len(names) >= 40
    assert set(LIGHT_MUTATIONS) <= set(IMAGE_MUTATIONS)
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
def test_image_entry_applies_exactly_once(mutation):
    with mutated_shader_dir(mutation) as d:
        with pytest.raises(MutationError, match="exactly once"):
            apply(mutation, d)  # already applied: the find text is gone
        changed = (d / mutation.file).read_text()
    assert changed != (DEFAULT_SHADER_DIR / mutation.file).read_text()
