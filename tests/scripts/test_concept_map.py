"""The docs' map of the code cannot go stale: scripts/concept_map.py regenerates the README's
folder map and docs/design.md's module map from the docstrings, and the docs name only paths
that exist in the repository."""

from __future__ import annotations

import importlib.util
import re
import sys

import pytest

from tests.helpers.paths import REPO, SCRIPTS
from vpt_common.packages import PROJECT_PACKAGES

_spec = importlib.util.spec_from_file_location("concept_map", SCRIPTS / "concept_map.py")
concept_map = importlib.util.module_from_spec(_spec)
sys.modules["concept_map"] = concept_map  # dataclasses look their module up there
_spec.loader.exec_module(concept_map)


def test_the_maps_in_the_docs_are_current():
    assert concept_map.stale() == [], "run: python scripts/concept_map.py --write"


def test_every_folder_and_module_says_what_it_is_for():
    assert concept_map.missing_summaries() == []


def _fake_repo(tmp_path):
    pkg = tmp_path / "scenes"
    pkg.mkdir()
    (pkg / "__init__.py").write_text('"""Scene input."""\n')
    (pkg / "loader.py").write_text('"""Reads glTF. More words."""\n')
    for name, kind in concept_map.TARGETS.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        begin, end = concept_map.BEGIN.format(kind=kind), concept_map.END.format(kind=kind)
        (tmp_path / name).write_text(f"# x\n{begin}\n{end}\n")
    concept_map.write(tmp_path)
    return pkg


def test_the_staleness_check_can_fail(tmp_path):
    """The companion: a docstring edited after the maps were written makes them stale."""
    pkg = _fake_repo(tmp_path)
    assert concept_map.stale(tmp_path) == []
    assert "`loader.py` — Reads glTF." in (tmp_path / "docs/design.md").read_text()
    (pkg / "loader.py").write_text('"""Reads glTF and GLB."""\n')
    assert concept_map.stale(tmp_path) == ["docs/design.md: the concept map is out of date"]
    (pkg / "bare.py").write_text("X = 1\n")
    assert concept_map.missing_summaries(tmp_path) == ["scenes/bare.py"]


# Paths the docs name in backquotes, under the repository's own top-level folders.
# `shared/` is the workplace's folder beside the checkout: naming it points outside the repo.
_TOP = (*PROJECT_PACKAGES, "tests", "scripts", "docs", "shared")
_PATH = re.compile(r"`((?:" + "|".join(_TOP) + r")/[A-Za-z0-9_./-]*)`")
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md")), REPO / "scenes/README.md",
        REPO / "reference/README.md"]


def _named_paths(text: str) -> set[str]:
    out = set()
    for m in _PATH.finditer(text):
        path = m.group(1).rstrip(".")
        if "*" in path or "{" in path or path.endswith("_"):
            continue  # a pattern or a prefix, not a file
        out.add(path)
    return out


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(REPO)))
def test_the_docs_name_only_paths_that_exist(doc):
    missing = sorted(p for p in _named_paths(doc.read_text()) if not (REPO / p).exists())
    assert missing == []


def test_the_path_check_can_fail():
    assert _named_paths("see `scenes/no_such_module.py` and `oracle/stats/`") == {
        "scenes/no_such_module.py", "oracle/stats/"}
    assert not (REPO / "scenes/no_such_module.py").exists()
