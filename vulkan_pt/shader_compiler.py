"""GLSL -> SPIR-V with glslangValidator, cached on disk by a hash of the sources.

The shader directory is a parameter: tests compile deliberately broken copies, and users may
point it at their own. The cache key covers the stage file, every file it includes (recursively,
as glslang resolves them), the compiler version and its flags, so editing any include
recompiles exactly what depends on it.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from scenes.errors import InputError
from vpt_common.atomic_write import atomic_file
from vpt_common.cache import cache_root

DEFAULT_SHADER_DIR = Path(__file__).resolve().parent / "shaders"
TARGET_FLAGS = ("--target-env", "vulkan1.3")
STAGES = {
    "raygen": "reference_view.rgen",
    "miss": "miss.rmiss",
    "shadow_miss": "shadow_miss.rmiss",
    "closest_hit": "closesthit.rchit",
    "any_hit": "anyhit.rahit",
}
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def cache_dir(root: Path | None = None) -> Path:
    """The SPIR-V cache under the cache root ``root`` (None: vpt_common.cache.cache_root())."""
    return (root if root is not None else cache_root()) / "spirv"


@lru_cache(maxsize=1)
def glslang_version() -> str:
    exe = shutil.which("glslangValidator")
    if exe is None:
        raise InputError(None, "glslangValidator not found (install glslang-tools: make setup)")
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, check=False)
    return out.stdout.strip()


def _source_closure(path: Path, seen: dict[Path, bytes]) -> None:
    """Every file `path` includes, relative to the including file (glslang's rule)."""
    path = path.resolve()
    if path in seen:
        return
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InputError(path, f"cannot read shader source: {e.strerror}") from None
    seen[path] = data
    for name in _INCLUDE.findall(data.decode("utf-8", errors="replace")):
        _source_closure(path.parent / name, seen)


def source_hash(stage_file: Path) -> str:
    seen: dict[Path, bytes] = {}
    _source_closure(stage_file, seen)
    h = hashlib.sha256()
    h.update(glslang_version().encode())
    h.update(" ".join(TARGET_FLAGS).encode())
    root = stage_file.resolve().parent
    for p in sorted(seen):
        h.update(os.path.relpath(p, root).encode())
        h.update(hashlib.sha256(seen[p]).digest())
    return h.hexdigest()


def compile_glsl(stage_file: Path, defines: dict[str, str] | None = None, *,
                 cache: Path | None = None) -> bytes:
    """Compiles one stage (or compute kernel) to SPIR-V, from the cache when unchanged; the
    cache lives under the cache root ``cache`` (None: the user's, vpt_common.cache)."""
    stage_file = Path(stage_file)
    defines = defines or {}
    key = source_hash(stage_file)
    if defines:
        key = hashlib.sha256((key + repr(sorted(defines.items()))).encode()).hexdigest()
    out = cache_dir(cache) / f"{stage_file.name}.{key[:32]}.spv"
    if out.exists():
        return out.read_bytes()
    with atomic_file(out) as tmp:
        cmd = ["glslangValidator", *TARGET_FLAGS, "-o", str(tmp)]
        cmd += [f"-D{k}={v}" for k, v in sorted(defines.items())]
        cmd.append(str(stage_file))
        res = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if res.returncode != 0:
            log = "\n".join(line for line in (res.stdout + res.stderr).splitlines() if line.strip())
            raise InputError(stage_file, f"shader compilation failed:\n{log}")
    return out.read_bytes()


@dataclass(frozen=True)
class ShaderSet:
    raygen: bytes
    miss: bytes
    shadow_miss: bytes
    closest_hit: bytes
    any_hit: bytes
    directory: Path


def check_shader_dir(path: Path, name: str = "shader_dir") -> None:
    """The one rule for a shader directory, what the pass and the kernels compile against: a
    folder holding ``include/`` (the concept includes the kernels link) and the five stages.
    ``name`` is what the caller's user calls it (``--shader-dir`` on the command line)."""
    path = Path(path)
    if not ((path / "include").is_dir() and all((path / f).is_file() for f in STAGES.values())):
        raise InputError(path, f"{name} is not a folder with include/ and "
                               f"{', '.join(STAGES.values())}: not a shader directory")


def compile_shader_set(shader_dir: Path | None = None) -> ShaderSet:
    directory = Path(shader_dir) if shader_dir is not None else DEFAULT_SHADER_DIR
    check_shader_dir(directory)
    blobs = {stage: compile_glsl(directory / name) for stage, name in STAGES.items()}
    return ShaderSet(directory=directory.resolve(), **blobs)
