"""Reference renders: K independent Mitsuba replicates -> mean and variance of the mean, cached.

Seeds: replicate k of a request with ``settings.seed = s`` renders with Mitsuba seed
``engines.replicates.replicate_seed(s, k, "mitsuba")`` = ``(s * 1000003 + k) mod 2**32``. A
replicate too large for one wavefront is rendered in passes;
pass p > 0 uses the seed ``uint32(sha256("vpt-reference:{replicate seed}:{p}")[:4], little)``.
Each replicate takes ``settings.spp`` samples per pixel, so the mean averages K * spp.

The result is the statistics core's ReplicateResult (linear radiance; moments and NaN / Inf /
negative counts defined there); ``info`` holds the variant, Mitsuba's version, the cache key,
whether it was a cache hit, and the settings.
"""

from __future__ import annotations

import hashlib
import json
import time
import warnings
import zipfile
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np

from engines.replicates import ReplicateResult, replicate_seed
from scenes.errors import InputError
from scenes.model import Scene
from scenes.settings import RenderSettings
from vpt_common.atomic_write import atomic_file
from vpt_common.cache import cache_root

MAX_SAMPLES_PER_PASS = 1 << 24  # lanes of one Mitsuba wavefront (memory, not speed)
CACHE_FORMAT = "2"


def pass_seed(rep_seed: int, p: int) -> int:
    if p == 0:
        return rep_seed
    digest = hashlib.sha256(f"vpt-reference:{rep_seed}:{p}".encode()).digest()
    return int.from_bytes(digest[:4], "little")


def default_cache_dir() -> Path:
    return cache_root() / "reference"


# ---------------------------------------------------------------------- cache key


def _hash_array(h, a: np.ndarray | None) -> None:
    if a is None:
        h.update(b"none")
        return
    a = np.ascontiguousarray(a)
    h.update(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())


def _hash_scene(h, scene: Scene) -> None:
    """The scene model itself: covers in-memory scenes, and loaders that post-process files."""
    for mesh in scene.meshes:
        h.update(f"mesh:{mesh.name}:{mesh.material}".encode())
        for a in (mesh.positions, mesh.indices, mesh.normals, mesh.texcoords, mesh.tangents,
                  mesh.texcoords1, mesh.colors):
            _hash_array(h, a)
    for inst in scene.instances:
        h.update(f"inst:{inst.mesh}".encode())
        _hash_array(h, np.asarray(inst.to_world, dtype=np.float64))
    for mat in scene.materials:
        h.update(repr(asdict(mat)).encode())
    for tex in scene.textures:
        h.update(f"tex:{tex.srgb}:{tex.wrap_s}:{tex.wrap_t}".encode())
        _hash_array(h, tex.pixels)
    if scene.camera is not None:
        h.update(f"cam:{scene.camera.yfov!r}:{scene.camera.znear!r}".encode())
        _hash_array(h, np.asarray(scene.camera.to_world, dtype=np.float64))
    for light in scene.lights:
        h.update(f"light:{tuple(light.irradiance)!r}".encode())
        _hash_array(h, np.asarray(light.direction, dtype=np.float64))
    if scene.env is not None:
        h.update(f"env:{scene.env.scale!r}:{scene.env.rotation_y_deg!r}".encode())
        _hash_array(h, np.asarray(scene.env.pixels))
    else:
        h.update(b"env:none")


# The modules whose code decides what a reference image is: a change to any of them (the
# exporter, the glTF BRDF plugin, the two-sided emitter, geometry and texture conversion, this
# renderer) must not be served stale results from the cache.
RENDERING_SOURCES = ("exporter.py", "gltf_bsdf.py", "two_sided_area.py", "geometry.py",
                     "textures.py", "mitsuba_env.py", "ground_truth.py")


def sources_digest() -> bytes:
    h = hashlib.sha256()
    here = Path(__file__).resolve().parent
    for name in RENDERING_SOURCES:
        h.update(name.encode())
        h.update(hashlib.sha256((here / name).read_bytes()).digest())
    return h.digest()


def cache_key(scene: Scene, settings: RenderSettings, replicates: int, variant: str) -> str:
    import mitsuba as mi

    from reference.exporter import EXPORTER_VERSION

    h = hashlib.sha256()
    h.update(f"vpt-reference-cache:{CACHE_FORMAT}:exporter:{EXPORTER_VERSION}".encode())
    h.update(sources_digest())
    h.update(f"mitsuba:{mi.__version__}:{variant}".encode())
    h.update(json.dumps(settings.to_json(), sort_keys=True).encode())
    h.update(f"replicates:{replicates}".encode())
    for path in scene.files:
        path = Path(path)
        try:
            content = path.read_bytes()
        except OSError as exc:
            raise InputError(path, f"cannot read scene file for the cache key ({exc})") from exc
        h.update(f"file:{path.name}:{len(content)}".encode())
        h.update(hashlib.sha256(content).digest())
    _hash_scene(h, scene)
    return h.hexdigest()


# ---------------------------------------------------------------------- cache files


def _load_cached(
    cache_dir: Path, key: str, shape: tuple[int, int, int]
) -> ReplicateResult | None:
    """The cached result of ``key`` if it is whole and of ``shape``; None means render again."""
    npz, meta = cache_dir / f"{key}.npz", cache_dir / f"{key}.json"
    if not (npz.is_file() and meta.is_file()):
        return None
    try:
        info = json.loads(meta.read_text())
        with np.load(npz) as arrays:
            images = {k: arrays[k] for k in ("mean", "variance_of_mean", "images")}
        info.pop("replicates", None)
        result = ReplicateResult(**images, **info)
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile):
        return None  # a torn or foreign file: render again and overwrite it
    if result.mean.shape != shape or result.variance_of_mean.shape != shape:
        return None  # a foreign entry under this key: its arrays do not fit the request
    result.info["cache_hit"] = True
    return result


def _store(cache_dir: Path, result: ReplicateResult) -> None:
    key = result.info["cache_key"]
    info = result.summary()
    info["info"] = {k: v for k, v in info["info"].items() if k != "cache_hit"}
    # npz first, json last: a reader finds the json only once both are complete
    with atomic_file(cache_dir / f"{key}.npz") as tmp, open(tmp, "wb") as f:
        np.savez_compressed(  # a file object: savez would append .npz to a name
            f,
            mean=result.mean,
            variance_of_mean=result.variance_of_mean,
            images=result.images,
        )
    with atomic_file(cache_dir / f"{key}.json") as tmp:
        tmp.write_text(json.dumps(info, indent=1, sort_keys=True))


# ---------------------------------------------------------------------- rendering


def _render_replicate(mi_scene, settings: RenderSettings, rep_seed: int) -> np.ndarray:
    import mitsuba as mi

    pixels = settings.width * settings.height
    per_pass = max(1, min(settings.spp, MAX_SAMPLES_PER_PASS // pixels))
    total = np.zeros((settings.height, settings.width, 3), dtype=np.float64)
    done, p = 0, 0
    while done < settings.spp:
        n = min(per_pass, settings.spp - done)
        image = mi.render(mi_scene, seed=pass_seed(rep_seed, p), spp=n)
        total += np.asarray(image, dtype=np.float64)[..., :3] * n
        done += n
        p += 1
    return total / settings.spp


def reference_cache_lookup(
    scene: Scene, settings: RenderSettings, replicates: int, cache_dir: Path | None = None,
    use_cache: bool = True,
) -> tuple[str, ReplicateResult | None]:
    """(cache key, the cached result or None): what a request needs before anything renders."""
    from reference.mitsuba_env import init_mitsuba

    if not isinstance(replicates, int) or replicates < 2:
        raise InputError(None, f"replicates={replicates!r}: need >= 2 for a variance estimate")
    settings.validate()
    key = cache_key(scene, settings, replicates, init_mitsuba())
    if not use_cache:
        return key, None
    cache_dir = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    return key, _load_cached(cache_dir, key, (settings.height, settings.width, 3))


def load_reference_scene(scene: Scene, settings: RenderSettings):
    """The Mitsuba scene of a request (its settings fix the film, sampler and depth): what
    render_replicate_range renders, which an engine may keep across the ranges it is given."""
    from reference.exporter import export_dict
    from reference.mitsuba_env import init_mitsuba

    settings.validate()
    init_mitsuba()
    import mitsuba as mi

    return mi.load_dict(export_dict(scene, settings))


def render_replicate_range(
    scene: Scene, settings: RenderSettings, first: int, stop: int,
    progress: Callable[[int], None] | None = None, mi_scene=None,
) -> tuple[list[np.ndarray], list[int], list[float]]:
    """(images, seeds, seconds) of replicates [first, stop): replicate k renders with
    ``replicate_seed(settings.seed, k)`` whatever else is rendered, so ranges rendered anywhere
    stack into the replicates of one request: the same seeds, the images equal to float32
    rounding (Mitsuba's LLVM threads add a pixel's samples in no fixed order, so two renders
    of one replicate, in one process too, may differ in the last bits). ``progress`` is told
    how many of the range are done: 0 before anything loads, then after each replicate.
    ``mi_scene``: the request's scene already loaded (load_reference_scene), which renders the
    same images."""
    tell = progress or (lambda _done: None)
    tell(0)
    if mi_scene is None:
        mi_scene = load_reference_scene(scene, settings)
    images, walls, seeds = [], [], []
    for k in range(first, stop):
        seed = replicate_seed(settings.seed, k, "mitsuba")
        start = time.perf_counter()
        images.append(_render_replicate(mi_scene, settings, seed))
        walls.append(time.perf_counter() - start)
        seeds.append(seed)
        tell(k + 1 - first)
    return images, seeds, walls


def reference_result(
    images: list[np.ndarray], seeds: list[int], walls: list[float], settings: RenderSettings,
    key: str,
) -> ReplicateResult:
    """The request's result from its replicates, with the provenance the cache keeps."""
    from reference.mitsuba_env import init_mitsuba

    variant = init_mitsuba()
    import mitsuba as mi

    return ReplicateResult.from_images(
        "mitsuba", images, seeds, settings.spp, walls,
        info={
            "variant": variant,
            "mitsuba_version": mi.__version__,
            "cache_key": key,
            "cache_hit": False,
            "settings": settings.to_json(),
        },
    )


def store_reference(result: ReplicateResult, cache_dir: Path | None = None) -> None:
    """Into the cache, atomically; a cache that cannot be written is a warning."""
    cache_dir = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    try:
        _store(cache_dir, result)
    except OSError as exc:  # the result is good; only the next run pays for the failure
        warnings.warn(f"{cache_dir}: reference not cached ({exc})", stacklevel=3)


def render_reference(
    scene: Scene,
    settings: RenderSettings,
    replicates: int = 4,
    cache_dir: Path | None = None,
    use_cache: bool = True,
    progress: Callable[[int], None] | None = None,
) -> ReplicateResult:
    """Render (or load from the cache) K = ``replicates`` independent Mitsuba replicates;
    ``progress`` as render_replicate_range's, never called on a cache hit."""
    key, cached = reference_cache_lookup(scene, settings, replicates, cache_dir, use_cache)
    if cached is not None:
        return cached
    images, seeds, walls = render_replicate_range(scene, settings, 0, replicates, progress)
    result = reference_result(images, seeds, walls, settings, key)
    if use_cache:
        store_reference(result, cache_dir)
    return result
