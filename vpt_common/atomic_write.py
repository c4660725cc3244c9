"""Atomic output files: written under a temporary name in the same folder, then renamed.

A reader (or a later run) sees either the previous file or the complete new one, never a torn
one: an interrupt (Ctrl-C), a crash or a full disk mid-write leaves at most nothing behind.
"""

from __future__ import annotations

import hashlib
import os
import socket
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from vpt_common.errors import InputError


def temporary_name(path: Path) -> Path:
    """A hidden sibling of ``path``: same folder (so the rename is atomic), unique per process
    and host (workers on several machines may share a cache folder). A name near the file
    system's limit gets a short hashed one (the final name still fits)."""
    owner = f"{socket.gethostname()}.{os.getpid()}"
    name = f".{path.name}.{owner}.tmp"
    if len(os.fsencode(name)) > 255:
        digest = hashlib.sha256(os.fsencode(f"{path.name}.{owner}")).hexdigest()[:16]
        name = f".vpt-{digest}.{os.getpid()}.tmp"
    return path.with_name(name)


@contextmanager
def atomic_file(path: Path) -> Iterator[Path]:
    """Yield a temporary path to write (a file or a symlink); on success it replaces ``path``,
    on any exception (KeyboardInterrupt included) it is removed. Write failures stay OSError:
    for caches, whose callers decide what a failure means."""
    path = Path(path)
    tmp = temporary_name(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        yield tmp
        os.replace(tmp, path)
    finally:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass  # its folder could not be created: there is nothing to remove


@contextmanager
def atomic_output(path: Path) -> Iterator[Path]:
    """``atomic_file`` for a file the user asked for: write failures become InputError naming
    ``path`` (exit code 2)."""
    try:
        with atomic_file(path) as tmp:
            yield tmp
    except OSError as exc:
        raise InputError(path, f"cannot write output ({exc.strerror or exc})") from exc


def write_text_atomic(path: Path, text: str) -> None:
    with atomic_output(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
