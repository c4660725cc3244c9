"""Write the scene corpus: ``python scenes/generate.py [--out scenes/] [--only NAME ...]``.

Each scene becomes ``NAME.gltf`` + ``NAME.bin`` (+ ``NAME_*.png``), ``NAME_env.exr`` when it has
an environment, and the manifest ``NAME.json`` (schema in scenes/README.md). Output is
byte-reproducible; tests/scenes/test_corpus.py regenerates and compares.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

if __package__ in (None, ""):  # run as a script: make `scenes` importable from the repo root
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from scenes.corpus import SCENES, SceneSpec
from scenes.procedural import write_env_map


def manifest(spec: SceneSpec) -> dict[str, Any]:
    return {
        "name": spec.name,
        "gltf": f"{spec.name}.gltf",
        "env": f"{spec.name}_env.exr" if spec.env is not None else None,
        "env_scale": float(spec.env_scale),
        "env_rotation_deg": float(spec.env_rotation_deg),
        "width": spec.width,
        "height": spec.height,
        "spp": spec.spp,
        "max_bounces": spec.max_bounces,
        "directional_lights": spec.directional_lights,
        "tests": list(spec.tests),
        "description": spec.description,
        **({"validate": dict(spec.validate)} if spec.validate is not None else {}),
    }


def write_scene(spec: SceneSpec, out: Path) -> list[Path]:
    paths = spec.gltf.write(out, spec.name)
    if spec.env is not None:
        paths.append(out / f"{spec.name}_env.exr")
        write_env_map(paths[-1], spec.env)
    paths.append(out / f"{spec.name}.json")
    paths[-1].write_text(json.dumps(manifest(spec), indent=2) + "\n")
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent,
                    help="output directory (default: scenes/)")
    ap.add_argument("--only", nargs="*", default=None, help="scene names to write")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    builders = {f.__name__: f for f in SCENES}
    unknown = set(args.only or ()) - builders.keys()
    if unknown:
        ap.error(f"unknown scenes: {', '.join(sorted(unknown))}")
    for name, build in builders.items():
        if args.only is None or name in args.only:
            paths = write_scene(build(), args.out)
            if not args.quiet:
                size = sum(p.stat().st_size for p in paths)
                print(f"{name:20s} {len(paths):2d} files {size / 1024:8.1f} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
