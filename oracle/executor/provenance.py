"""What a replicate was rendered with: the project's sources, the Vulkan driver (Mesa's version on
lavapipe) and Mitsuba's version and variant. A worker whose provenance differs from what the
coordinator asked for refuses the job with one line, so a verdict never mixes builds."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, fields
from functools import lru_cache
from importlib import metadata
from pathlib import Path

PROJECT_PACKAGES = ("scenes", "engines", "vulkan_pt", "reference", "oracle", "vpt_common")
SOURCE_SUFFIXES = {".py", ".glsl", ".h", ".cpp", ".comp", ".rgen", ".rchit", ".rahit", ".rmiss"}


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
