"""The one mutation type (oracle/catalogues/mutation.py): a find text that does not occur exactly
once fails loudly, and a mutated copy changes the copy, never its source."""

from __future__ import annotations

import pytest

from oracle.catalogues.mutation import Mutation, MutationError, apply, mutated_copy


def _mutation(find: str) -> Mutation:
    return Mutation("m", "sub/f.txt", find, "B", "a test entry", ())


@pytest.mark.parametrize("text", ["no match here", "A twice: A"])
def test_a_find_text_not_there_exactly_once_fails_loudly(tmp_path, text):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "f.txt").write_text(text)
    with pytest.raises(MutationError, match=f"{text.count('A')} times"):
        apply(_mutation("A"), tmp_path)
    assert (tmp_path / "sub" / "f.txt").read_text() == text  # nothing half-applied


def test_the_copy_is_mutated_and_the_source_is_not(tmp_path):
    src = tmp_path / "src"
    (src / "sub").mkdir(parents=True)
    (src / "sub" / "f.txt").write_text("x A y")
    with mutated_copy(src, "copy", _mutation("A"), prefix="vpt-test-") as copy:
        assert copy.name == "copy"
        assert (copy / "sub" / "f.txt").read_text() == "x B y"
    assert not copy.exists()
    assert (src / "sub" / "f.txt").read_text() == "x A y"
