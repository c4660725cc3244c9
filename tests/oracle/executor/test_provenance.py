"""The one provenance module (oracle/executor/provenance.py): the git revision string, and what a
kept output records — the revision, the project's version and digest, the libraries' versions,
then the caller's own fields — as JSON and as EXR attributes; its digest covers every package of
the one list."""

from __future__ import annotations

import re
from pathlib import Path

from oracle.executor import provenance
from vpt_common.packages import PROJECT_PACKAGES


def test_git_revision(tmp_path: Path) -> None:
    assert provenance.git_revision(tmp_path) == "unknown"
    here = provenance.git_revision(Path(__file__).parent)
    assert here == "unknown" or re.fullmatch(r"[0-9a-f]{4,40}(-dirty)?", here)


def test_a_record_holds_the_build_then_the_callers_fields():
    rec = provenance.record(master_seed=7, settings={"spp": 4})
    assert list(rec)[:6] == ["git_revision", "project", "created_utc", "python", "platform",
                             "versions"]
    assert rec["project"] == provenance.project_version()
    assert set(rec["versions"]) == set(provenance.LIBRARIES)
    assert rec["master_seed"] == 7 and rec["settings"] == {"spp": 4}


def test_exr_attributes_are_prefixed_strings_with_the_revision():
    attrs = provenance.exr_attributes(kind="test", seed="3")
    assert attrs["vpt_kind"] == "test" and attrs["vpt_seed"] == "3"
    assert attrs["vpt_git_revision"] == provenance.git_revision()
    assert attrs["vpt_project"] == provenance.project_version()
    assert all(k.startswith("vpt_") and isinstance(v, str) for k, v in attrs.items())


def test_the_digest_covers_every_listed_package(monkeypatch):
    """Each package of the one list is hashed: dropping one from the list changes the digest."""
    whole = provenance.project_version()
    provenance.project_version.cache_clear()
    monkeypatch.setattr(provenance, "PROJECT_PACKAGES", PROJECT_PACKAGES[:-1])
    try:
        assert provenance.project_version() != whole
    finally:
        provenance.project_version.cache_clear()
