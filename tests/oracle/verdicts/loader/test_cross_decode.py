"""The second decode (trimesh) of every corpus glTF agrees with the loader; and it can fail: a
loader whose node TRS is composed T S R, run on a mutated copy, disagrees with it."""

from __future__ import annotations

from pathlib import Path

import pytest

import scenes
from oracle.catalogues.loader import BY_NAME, mutated_scenes
from oracle.verdicts.image.mutants import run_loader_checks
from oracle.verdicts.loader.cross_decode import cross_decode

CORPUS = sorted(Path(scenes.__file__).resolve().parent.glob("*.gltf"))


@pytest.mark.parametrize("path", CORPUS, ids=lambda p: p.stem)
def test_corpus_file_decodes_alike(path):
    report = cross_decode(path)
    assert report.agrees, report.mismatches
    assert "triangles" in report.compared


def test_most_of_the_corpus_is_compared_in_full():
    """trimesh's gaps (sparse, quantized) leave only a few meshes out of the comparison."""
    reports = [cross_decode(p) for p in CORPUS]
    assert sum(r.triangles for r in reports) > 50_000
    assert sum("camera pose" in r.compared for r in reports) >= len(CORPUS) - 2


def test_a_loader_defect_makes_the_decodes_disagree():
    with mutated_scenes(BY_NAME["node_trs_as_tsr"]) as parent:
        outcome = run_loader_checks(parent, ["cross_decode"])["cross_decode"]
    assert not outcome["passed"] and "world positions" in outcome["note"]
