"""Bad input: a message that names the file and the problem (the CLI exits with code 2).

InputError lives in the leaf package ``vpt_common`` (its output writers raise it too); it is
re-exported here because every scene-input module raises it."""

from __future__ import annotations

from vpt_common.errors import InputError

__all__ = ["InputError", "SceneNotice"]


class SceneNotice(UserWarning):
    """What the loader assumed for a file that lacks something (a camera, a light); the CLI
    prints it as one line on stderr."""
