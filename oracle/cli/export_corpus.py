"""`vpt export-corpus DIR`: what another renderer needs to be judged through the file engine — the
scenes (manifests, glTF, buffers, textures, environment maps, copied as they are), and
``requests.json``: per scene the size, path length, camera source and every replicate the verdict
will ask for (purpose, seed, spp, the file name to write). ``--render ENGINE`` also renders every
request with that engine into ``DIR/replicates`` in the file layout (engines/files.py), so
``vpt validate --engine files:DIR/replicates`` judges them: with ``--render vpt``, the built-in
pass's own replicates, which give the built-in verdict's p-values exactly.

Exit status: 0 written, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path
from typing import Any

from tqdm import tqdm

from engines import files
from engines.contract import EngineConfig, request_seeds
from engines.registry import make_engine
from engines.replicates import SEED_STRIDES
from oracle.cli.common import write_json
from oracle.cli.output_paths import check_output_folder
from oracle.verdicts.image.validate import (
    EngineRequests,
    ValidateOptions,
    corpus,
    engine_requests,
)
from scenes import load_scene
from scenes.errors import InputError
from scenes.manifest import load_manifest

FORMAT = "vpt-export-corpus 1"
REPLICATES = "replicates"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export-corpus",
        help="write the corpus and the replicate requests another renderer must answer",
        description=(
            "Copy the validate corpus (or the scenes named) into DIR/scenes and write "
            "DIR/requests.json: every replicate `vpt validate` will ask of an engine under "
            "test (seed, spp, size, file name). Render them with any renderer into "
            "DIR/replicates/<scene>/ as docs/engines.md says, then judge them with "
            "`vpt validate --engine files:DIR/replicates`."),
    )
    p.add_argument("directory", type=Path, metavar="DIR", help="output folder")
    p.add_argument("scenes", nargs="*", type=Path,
                   help="manifests (default: the CI corpus, every manifest whose 'tests' "
                        "names 'validate')")
    p.add_argument("--seed", type=int, default=1,
                   help="the verdict's master seed the requests are for (vpt validate --seed)")
    p.add_argument("--render", metavar="ENGINE",
                   help="also render every request with this engine (e.g. vpt) into "
                        "DIR/replicates")
    p.add_argument("--device", choices=("lavapipe", "gpu"), default="lavapipe",
                   help="the device --render renders on")
    p.set_defaults(handler=run)


def _scene_files(manifest_path: Path) -> list[Path]:
    """The manifest and every file it and its glTF name (buffers, images), relative ones only."""
    manifest = load_manifest(manifest_path)
    out = [manifest_path, manifest.gltf]
    if manifest.env is not None:
        out.append(manifest.env)
    if manifest.gltf.suffix == ".gltf":
        document = json.loads(manifest.gltf.read_text())
        for item in [*document.get("buffers", []), *document.get("images", [])]:
            uri = item.get("uri")
            if uri and not uri.startswith("data:"):
                out.append(manifest.gltf.parent / uri)
    return out


def _replicate_list(settings: Any, count: int, purpose: str) -> dict[str, Any]:
    seeds = request_seeds(settings, 0, count, files.SEED_STREAM)
    return {"purpose": purpose, "spp": settings.spp, "master_seed": settings.seed,
            "replicates": [{"k": k, "seed": s, "file": f"{purpose}_{k:04d}.exr"}
                           for k, s in enumerate(seeds)]}


def scene_entry(req: EngineRequests, scene_file: str) -> dict[str, Any]:
    return {
        "name": req.name, "scene": scene_file, "folder": f"{REPLICATES}/{req.path.stem}",
        "width": req.test.width, "height": req.test.height,
        "max_bounces": req.test.max_bounces, "camera": "the manifest's (else the file's first)",
        "surface": {"spp": req.surface.spp, "seed": req.surface.seed,
                    "file": files.SURFACE_FILE, "optional": True},
        "requests": [_replicate_list(req.pilot, req.pilot_replicates, "pilot"),
                     _replicate_list(req.test, req.replicates, "test")],
    }


def render_requests(root: Path, req: EngineRequests, engine_spec: str, device: str) -> None:
    """Every request of one scene by ``engine_spec``, written in the file layout."""
    engine = make_engine(engine_spec, EngineConfig(device=device))
    path = req.path.resolve()
    scene, _ = load_scene(path)
    if (reason := engine.unsupported(path, scene)) is not None:
        raise InputError(path, f"engine {engine_spec!r} cannot render it: {reason}")
    mask = engine.surface_mask(path, scene, req.surface)
    if mask is not None:
        files.write_surface(root, path, mask)
    for purpose, settings, count in (("pilot", req.pilot, req.pilot_replicates),
                                     ("test", req.test, req.replicates)):
        for k in tqdm(range(count), desc=f"{req.name} {purpose}", leave=False):
            r = engine.render_range(path, settings, k, k + 1)
            files.write_replicate(root, path, f"{purpose}_{k:04d}", r.images[0], r.seeds[0],
                                  settings.spp, r.seconds[0], r.counters)


def run(args: argparse.Namespace) -> int:
    check_output_folder(args.directory, "DIR")
    paths = list(args.scenes) or corpus()
    for path in paths:
        if not path.is_file() or path.suffix != ".json":
            raise InputError(path, "not a scene manifest (.json)")
    opts = ValidateOptions(master_seed=args.seed, device=args.device)
    target = args.directory / "scenes"
    target.mkdir(parents=True, exist_ok=True)
    entries = []
    for path in paths:
        req = engine_requests(path, opts)
        for f in _scene_files(path):
            shutil.copy2(f, target / f.name)
        entries.append(scene_entry(req, f"scenes/{path.name}"))
        if args.render:
            render_requests(args.directory / REPLICATES, req, args.render, args.device)
    write_json(args.directory / "requests.json", {
        "format": FORMAT, "master_seed": args.seed,
        "seed_rule": f"replicate k of a request with master seed s has seed "
                     f"(s * {SEED_STRIDES[files.SEED_STREAM]} + k) mod 2^32",
        "layout": "DIR/replicates/<scene file stem>/<file>: float32 R, G, B linear radiance "
                  "(the replicate's mean over its spp samples), header attributes vpt_seed, "
                  "vpt_spp (optional vpt_seconds, vpt_nan_samples, vpt_inf_samples, "
                  "vpt_negative_samples); firefly clamping off (docs/engines.md)",
        "judge": "vpt validate --engine files:DIR/replicates "
                 + " ".join(f"DIR/scenes/{p.name}" for p in paths),
        "rendered_by": args.render,
        "scenes": entries})
    print(f"vpt export-corpus: {len(paths)} scene(s) and their requests in {args.directory}"
          + (f"; replicates by {args.render} in {args.directory / REPLICATES}"
             if args.render else ""))
    return 0
