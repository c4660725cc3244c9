"""Provenance, written in one place: what a result was made with.

Of a replicate: the project's sources, the Vulkan driver (Mesa's version on lavapipe) and
Mitsuba's version and variant. A worker whose provenance differs from what the coordinator asked
for refuses the job with one line, so a verdict never mixes builds.

Of an output a user keeps (the report's provenance.json, `vpt stress --json`, the EXR attributes
of `vpt render` and `vpt mitsuba`): the source revision and the project's version and digest,
when it was made, Python, the platform and the libraries' versions, then what the caller names
(its settings, seeds, device).
"""

from __future__ import annotations

import datetime
import hashlib
import os
import platform
import subprocess
import sys
from dataclasses import dataclass, fields
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any

from vpt_common.packages import PROJECT_PACKAGES, SOURCE_SUFFIXES

REPO = Path(__file__).resolve().parents[2]  # the checkout (an installed wheel has no git)
# The third-party libraries whose versions an output records.
LIBRARIES = ("mitsuba", "drjit", "pyoidn", "flip-evaluator", "numpy", "scipy")


class ProvenanceMismatchError(RuntimeError):
    """A worker built or installed differently from the coordinator: one line, no retry."""


@dataclass(frozen=True)
class Provenance:
    project: str  # package version and a digest of every source file of the project's packages
    vulkan_driver: str = ""  # e.g. "llvmpipe Mesa 25.0.7 (LLVM 15.0.6)"; "" when not asked
    mitsuba: str = ""  # "3.9.1 llvm_ad_rgb"; "" when not asked

    def mismatches(self, other: Provenance) -> list[str]:
        """Fields where both sides state a value and the values differ."""
        out = []
        for f in fields(self):
            mine, theirs = getattr(self, f.name), getattr(other, f.name)
            if mine and theirs and mine != theirs:
                out.append(f"{f.name} {theirs!r} where the coordinator has {mine!r}")
        return out


def _package_root(name: str) -> Path | None:
    import importlib.util

    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(next(iter(spec.submodule_search_locations)))


@lru_cache(maxsize=1)
def project_version() -> str:
    """``version+digest``: the digest covers every source file, so an edited checkout, another
    commit or another installed wheel all read differently."""
    try:
        version = metadata.version("vpt-oracle")
    except metadata.PackageNotFoundError:
        version = "unknown"
    h = hashlib.sha256()
    for pkg in PROJECT_PACKAGES:
        root = _package_root(pkg)
        if root is None:
            continue
        for path in sorted(root.rglob("*")):
            if path.suffix in SOURCE_SUFFIXES and "__pycache__" not in path.parts:
                h.update(f"{pkg}/{path.relative_to(root).as_posix()}".encode())
                h.update(hashlib.sha256(path.read_bytes()).digest())
    return f"{version}+{h.hexdigest()[:16]}"


def mitsuba_provenance() -> str:
    from reference.mitsuba_env import init_mitsuba

    variant = init_mitsuba()
    import mitsuba as mi

    return f"{mi.__version__} {variant}"


def local(vulkan_driver: str = "", mitsuba: bool = False) -> Provenance:
    """This process's provenance; the driver and Mitsuba only where a job needs them."""
    return Provenance(project_version(), vulkan_driver, mitsuba_provenance() if mitsuba else "")


def check(expected: Provenance, actual: Provenance, worker: str) -> None:
    bad = expected.mismatches(actual)
    if bad:
        raise ProvenanceMismatchError(f"worker {worker} refuses the job: " + "; ".join(bad))


# ---- what a kept output was made with ---------------------------------------------------------


def git_revision(repo: Path = REPO) -> str:
    """Short commit hash, with "-dirty" if tracked files differ from it; "unknown" outside git."""
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}  # never touch the index (read-only query)

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", "-C", str(repo), *args],
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
            env=env,
        ).stdout.strip()

    try:
        revision = git("rev-parse", "--short", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return f"{revision}-dirty" if dirty else revision


def library_versions(names: tuple[str, ...] = LIBRARIES) -> dict[str, str]:
    def version(name: str) -> str:
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return "not installed"

    return {name: version(name) for name in names}


def vulkan_device(context: Any) -> dict[str, Any]:
    """The Vulkan device a context renders on, as an output records it."""
    return {"device": context.device_name, "driver": context.driver_name,
            "is_cpu": bool(context.is_cpu)}


def record(**named: Any) -> dict[str, Any]:
    """What a kept output was made with, as JSON: the source revision, the project's version and
    digest, when, Python, the platform and the libraries' versions, then ``named``."""
    return {
        "git_revision": git_revision(),
        "project": project_version(),
        "created_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M:%S"),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "versions": library_versions(),
        **named,
    }


def exr_attributes(**named: str) -> dict[str, str]:
    """What an image was made with, as EXR string attributes: ``vpt_<name>`` for each of
    ``named``, the source revision and the project's version and digest."""
    return {**{f"vpt_{k}": v for k, v in named.items()},
            "vpt_git_revision": git_revision(), "vpt_project": project_version()}
