"""Atomic output files: written under a temporary name in the same folder, then renamed.

A reader (or a later run) sees either the previous file or the complete new one, never a torn
one: an interrupt (Ctrl-C), a crash or a full disk mid-write leaves at most nothing behind.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from scenes.errors import InputError


def temporary_name(path: Path) -> Path:
    """A hidden sibling of ``path``: same folder (so the rename is atomic), unique per process.
    A name near the file system's limit gets a short hashed one (the final name still fits)."""
    name = f".{path.name}.{os.getpid()}.tmp"
    if len(os.fsencode(name)) > 255:
        digest = hashlib.sha256(os.fsencode(path.name)).hexdigest()[:16]
        name = f".vpt-{digest}.{os.getpid()}.tmp"
    return path.with_name(name)


@contextmanager
def atomic_output(path: Path) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path``, on any exception
    (KeyboardInterrupt included) it is removed. Write failures become InputError naming
    ``path`` (exit code 2)."""
    path = Path(path)
    tmp = temporary_name(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        raise InputError(path, f"cannot write output ({exc.strerror or exc})") from exc
    finally:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass  # its folder could not be created: there is nothing to remove


def write_text_atomic(path: Path, text: str) -> None:
    with atomic_output(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
