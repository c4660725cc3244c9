"""The bare-traversal baseline: the shader folder under test with its closest-hit and miss
stages replaced by trivial ones (``bare_traversal/``): no vertex fetch, material, texture, env
lookup or NEE sampling, one hashed bounce direction and one shadow ray per vertex. Raygen,
any-hit and shadow miss stay the folder's own, so rays are traced and counted exactly as the
path tracer does; its rays/s is lavapipe's traversal limit with this raygen."""

from __future__ import annotations

import shutil
from pathlib import Path

from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR, STAGES

BARE_DIR = Path(__file__).resolve().parent / "bare_traversal"
BARE_STAGES = ("closest_hit", "miss")


def stage_bare_shaders(dest: Path, shader_dir: Path | None = None) -> Path:
    """A shader folder at ``dest``: ``shader_dir``'s stages (default the pass's own) with the
    bare closest-hit and miss, and ``include`` linked to ``shader_dir/include``."""
    src = Path(shader_dir) if shader_dir is not None else DEFAULT_SHADER_DIR
    dest.mkdir(parents=True, exist_ok=True)
    for stage, name in STAGES.items():
        shutil.copyfile((BARE_DIR if stage in BARE_STAGES else src) / name, dest / name)
    link = dest / "include"
    if link.is_symlink() or link.exists():
        link.unlink()
    link.symlink_to((src / "include").resolve(), target_is_directory=True)
    return dest
