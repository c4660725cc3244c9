"""The one type of a deliberate defect: an exact, unique text replacement in one file of a copy
of a source folder (a shader directory, the ``scenes`` package), naming the checks that must
reject it.

When the sources change so that a ``find`` text no longer occurs exactly once, applying the
mutation raises :class:`MutationError`: the catalogue fails loudly instead of quietly testing an
unmutated copy. What ``caught_by`` names is each catalogue's own: shader checks
(oracle/shader_checks/registry.py), ``validate:<scene>``, or loader checks.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path


class MutationError(RuntimeError):
    pass


@dataclass(frozen=True)
class Mutation:
    name: str
    file: str  # relative to the folder it applies to (the shader directory, the scenes package)
    find: str  # must occur exactly once
    replace: str
    description: str
    caught_by: tuple[str, ...]


def apply(mutation: Mutation, root: Path) -> None:
    """Applies ``mutation`` in place to the (copied) folder ``root``."""
    path = Path(root) / mutation.file
    text = path.read_text()
    count = text.count(mutation.find)
    if count != 1:
        raise MutationError(
            f"mutation {mutation.name!r}: {mutation.file} contains its find text {count} times "
            f"(expected exactly once); update the catalogue to the current shader")
    path.write_text(text.replace(mutation.find, mutation.replace))


@contextmanager
def mutated_copy(source: Path, name: str, *mutations: Mutation, prefix: str,
                 ignore: Callable[[str, list[str]], set[str]] | None = None) -> Iterator[Path]:
    """A copy of the folder ``source``, as ``name`` in a temporary folder (``prefix``), with
    ``mutations`` applied; removed on exit."""
    with tempfile.TemporaryDirectory(prefix=prefix) as tmp:
        copy = Path(shutil.copytree(source, Path(tmp) / name, ignore=ignore))
        for m in mutations:
            apply(m, copy)
        yield copy
