"""Output paths checked before any work: a render must not run for minutes and then fail on a
folder it cannot write. Missing folders are fine (they are created when the output is written);
a file where a folder must be, an unwritable folder or an overlong name is refused."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from scenes.errors import InputError

NAME_MAX = 255  # bytes of one path component on Linux file systems


def check_output_file(path: Path, option: str, suffix: str | None = None) -> None:
    """``path`` can be written as a file (by ``option``), with ``suffix`` if given."""
    path = Path(path)
    if suffix is not None and path.suffix.lower() != suffix:
        raise InputError(path, f"{option} must name a {suffix} file")
    if path.is_dir():
        raise InputError(path, f"{option} is a folder, expected a file")
    _check_name(path, option)
    _check_folder_writable(path.parent, path, option)


def check_output_folder(path: Path, option: str) -> None:
    """``path`` is, or can be created as, a writable folder."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(path, f"{option} exists and is not a folder")
    _check_name(path, option)
    _check_folder_writable(path, path, option)


def _check_name(path: Path, option: str) -> None:
    for part in path.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise InputError(path, f"{option}: a path component is longer than {NAME_MAX} bytes")


def _check_folder_writable(folder: Path, subject: Path, option: str) -> None:
    """The nearest existing ancestor of ``folder`` is a folder we can create files in."""
    existing = folder.absolute()
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(subject, f"{option}: cannot create a folder under the file {existing}")
    try:
        # An unnamed temporary file (O_TMPFILE where available): a real probe, root included,
        # that leaves no entry behind.
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        raise InputError(
            subject, f"{option}: folder {existing} is not writable ({exc.strerror or exc})"
        ) from exc
