"""Where vpt keeps what it computed once: ``$VPT_CACHE_DIR`` (unset or empty: ``~/.cache/vpt``),
one folder per kind below it (reference/, spirv/, pipelines/, kernel-stage/, the blue-noise
tables at its top). Read at each call, so a test or a tool that sets the variable is followed."""

from __future__ import annotations

import os
from pathlib import Path


def cache_root() -> Path:
    root = os.environ.get("VPT_CACHE_DIR")
    return Path(root) if root else Path.home() / ".cache" / "vpt"
