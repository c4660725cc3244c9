"""The file engine (``--engine files:DIR``): replicates any renderer wrote as EXR files, judged with
the same verdict and report as the built-in pass.

The layout (docs/engines.md has it in full): ``DIR/<scene>/`` per scene, ``<scene>`` the scene
file's stem, holding one EXR per replicate — float32 (or half) channels R, G, B of linear radiance,
the replicate's mean over its samples, at the request's size — whose header carries string
attributes ``vpt_seed`` (the replicate's seed, as `vpt export-corpus` lists it) and ``vpt_spp``
(samples per pixel); optional ``vpt_seconds`` (sampling time) and ``vpt_nan_samples``,
``vpt_inf_samples``, ``vpt_negative_samples`` (samples the renderer counted as invalid and left
out). File names are free (``test_0007.exr`` is what this module writes): a replicate is found by
its (seed, spp), so a request the folder cannot serve is an error naming the folder, the seed and
the spp, never a silently reused file. ``surface.exr`` (channel Y: 1 where the camera ray hits a
surface) is optional; without it every pixel weighs in the image level.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from engines.contract import (
    INVALID_COUNTERS,
    EngineConfig,
    ReplicateRange,
    request_seeds,
)
from scenes.model import Scene
from scenes.settings import RenderSettings
from vpt_common.errors import InputError
from vpt_common.exr import read_exr, read_file_channels, write_exr

SEED_STREAM = "vulkan"  # the seeds of the side under test (engines.replicates.SEED_STRIDES)
SURFACE_FILE = "surface.exr"
SEED_KEY, SPP_KEY, SECONDS_KEY = "vpt_seed", "vpt_spp", "vpt_seconds"
COUNTER_KEYS = {f"vpt_{name}": name for name in INVALID_COUNTERS}


def scene_folder(root: Path, scene_path: Path) -> Path:
    return Path(root) / Path(scene_path).stem


def replicate_header(seed: int, spp: int, seconds: float | None = None,
                     counters: dict[str, float] | None = None) -> dict[str, str]:
    """The header attributes of one replicate file."""
    header = {SEED_KEY: str(seed), SPP_KEY: str(spp)}
    if seconds is not None:
        header[SECONDS_KEY] = repr(float(seconds))
    for key, name in COUNTER_KEYS.items():
        if counters and name in counters:
            header[key] = str(int(counters[name]))
    return header


def write_replicate(root: Path, scene_path: Path, name: str, image: np.ndarray, seed: int,
                    spp: int, seconds: float | None = None,
                    counters: dict[str, float] | None = None) -> Path:
    """One replicate into the layout (what a renderer written in Python would call)."""
    path = scene_folder(root, scene_path) / f"{name}.exr"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_exr(path, np.asarray(image, dtype=np.float32),
              header=replicate_header(seed, spp, seconds, counters))
    return path


def write_surface(root: Path, scene_path: Path, mask: np.ndarray) -> Path:
    path = scene_folder(root, scene_path) / SURFACE_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    mask = np.asarray(mask, dtype=np.float32)
    write_exr(path, np.repeat(mask[..., None], 3, axis=-1), header={"vpt_kind": "surface"})
    return path


def _int_attribute(path: Path, attributes: dict[str, str], key: str) -> int:
    if key not in attributes:
        raise InputError(path, f"replicate file has no {key!r} header attribute "
                               "(docs/engines.md, the file layout)")
    try:
        return int(attributes[key])
    except ValueError:
        raise InputError(path, f"header attribute {key}={attributes[key]!r} is not an "
                               "integer") from None


@dataclass
class FileEngine:
    """Replicates read from ``root``; nothing is rendered."""

    root: Path
    config: EngineConfig = field(default_factory=EngineConfig)
    name: str = "files"
    seed_stream: str = SEED_STREAM
    _index: dict[Path, dict[tuple[int, int], Path]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.root = Path(self.root).resolve()
        if not self.root.is_dir():
            raise InputError(self.root, "--engine files:DIR: not a folder")
        if self.config.shader_dir is not None:
            raise InputError(self.root, "the file engine renders nothing: --shader-dir does "
                                        "not apply")

    def _scene_index(self, scene_path: Path) -> dict[tuple[int, int], Path]:
        """(seed, spp) -> file, for one scene's folder, read once per process."""
        folder = scene_folder(self.root, scene_path)
        if folder not in self._index:
            index: dict[tuple[int, int], Path] = {}
            for path in sorted(folder.glob("*.exr")):
                if path.name == SURFACE_FILE:
                    continue
                _, attributes = read_file_channels(path)
                key = (_int_attribute(path, attributes, SEED_KEY),
                       _int_attribute(path, attributes, SPP_KEY))
                if key in index:
                    raise InputError(path, f"seed {key[0]} at {key[1]} spp is also in "
                                           f"{index[key].name}: one file per replicate")
                index[key] = path
            self._index[folder] = index
        return self._index[folder]

    def unsupported(self, scene_path: Path, scene: Scene) -> str | None:
        folder = scene_folder(self.root, scene_path)
        if not folder.is_dir():
            return f"no folder {folder} (this renderer wrote no replicates of the scene)"
        if not self._scene_index(scene_path):
            return f"no replicate files in {folder}"
        return None

    def provenance(self) -> str:
        """The folder and a digest of its files' names, sizes and times: a worker that sees
        other files refuses the job."""
        h = hashlib.sha256()
        for path in sorted(self.root.rglob("*.exr")):
            stat = path.stat()
            h.update(f"{path.relative_to(self.root)}:{stat.st_size}:{stat.st_mtime_ns}".encode())
        return f"files {self.root} {h.hexdigest()[:16]}"

    def render_range(self, scene_path: Path, settings: RenderSettings, first: int,
                     stop: int) -> ReplicateRange:
        index = self._scene_index(scene_path)
        folder = scene_folder(self.root, scene_path)
        seeds = request_seeds(settings, first, stop, self.seed_stream)
        images, seconds = [], []
        counters: dict[str, float] = {}
        for k, seed in zip(range(first, stop), seeds, strict=True):
            path = index.get((seed, settings.spp))
            if path is None:
                raise InputError(folder, f"no replicate with {SEED_KEY}={seed} and "
                                         f"{SPP_KEY}={settings.spp} (replicate {k} of master "
                                         f"seed {settings.seed}; `vpt export-corpus` lists "
                                         "every request)")
            rgb, attributes = read_exr(path)
            if rgb.shape[:2] != (settings.height, settings.width):
                raise InputError(path, f"{rgb.shape[1]}x{rgb.shape[0]} pixels where the request "
                                       f"is {settings.width}x{settings.height}")
            images.append(rgb[..., :3])
            seconds.append(float(attributes.get(SECONDS_KEY, "0")))
            for key, name in COUNTER_KEYS.items():
                if key in attributes:
                    counters[name] = counters.get(name, 0) + _int_attribute(path, attributes, key)
        return ReplicateRange(seeds, np.stack(images), seconds, counters)

    def surface_mask(self, scene_path: Path, scene: Scene,
                     settings: RenderSettings) -> np.ndarray | None:
        path = scene_folder(self.root, scene_path) / SURFACE_FILE
        if not path.is_file():
            return None
        rgb, _ = read_exr(path)
        if rgb.shape[:2] != (settings.height, settings.width):
            raise InputError(path, f"{rgb.shape[1]}x{rgb.shape[0]} pixels where the scene is "
                                   f"{settings.width}x{settings.height}")
        return rgb[..., 0] > 0.5

    def info(self, counters: dict[str, float]) -> dict[str, Any]:
        return {"files": str(self.root)}

    def shader_hooks(self) -> None:
        return None


def make(argument: str | None, config: EngineConfig) -> FileEngine:
    """The entry point ``files``: ``files:DIR``."""
    if not argument:
        raise InputError(None, "--engine files needs a folder: --engine files:DIR")
    return FileEngine(Path(argument), config)
