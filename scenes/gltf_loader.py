"""The glTF reader's public entry point (``load_gltf``) and limits, kept at this path for its
callers; the reader itself is the ``scenes.gltf`` package, one module per concept."""

import scenes.gltf as _gltf
from scenes.gltf import *  # noqa: F403  (the package's public names, __all__)

__all__ = _gltf.__all__
