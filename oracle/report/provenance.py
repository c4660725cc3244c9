"""What a report was made with: revision, library versions, device, settings and seeds."""

from __future__ import annotations

import datetime
import platform
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

from oracle.imageio import git_revision

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("mitsuba", "drjit", "pyoidn", "flip-evaluator", "numpy", "scipy")


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "not installed"


def collect(device: str, settings: dict[str, Any]) -> dict[str, Any]:
    from vulkan_pt.renderer import open_context

    ctx = open_context(device)
    return {
        "git_revision": git_revision(REPO),
        "created_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M:%S"),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "vulkan": {"device": ctx.device_name, "driver": ctx.driver_name,
                   "is_cpu": bool(ctx.is_cpu)},
        "versions": {p: _version(p) for p in PACKAGES},
        "settings": settings,
    }
