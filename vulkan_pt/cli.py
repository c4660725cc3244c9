"""The `vpt` command line: render, bench, and the Mitsuba side's export / reference."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

from vulkan_pt.errors import EXIT_BAD_INPUT, EXIT_NO_DEVICE, DeviceError, InputError

DEFAULT_SCENE = Path(__file__).resolve().parent.parent / "scenes" / "default.json"


def add_scene_options(p: argparse.ArgumentParser) -> None:
    """Options every command that renders a scene shares (both renderers take them)."""
    p.add_argument("scene", type=Path, help="glTF 2.0 file (.gltf/.glb) or a scenes/ manifest")
    p.add_argument("--env", type=Path, help="lat-long environment map (.exr or .hdr)")
    p.add_argument("--width", type=int, help="image width (default: manifest, else 256)")
    p.add_argument("--height", type=int, help="image height (default: manifest, else 256)")
    p.add_argument("--max-bounces", type=int, help="surface vertices that gather light (default 8)")
    p.add_argument(
        "--seed", type=int, default=0, help="render seed (replicates use distinct seeds)"
    )
    p.add_argument("--strict", action="store_true", help="unsupported glTF features are errors")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vpt",
        description="Vulkan ray-tracing reference-view path tracer and its Mitsuba 3 oracle",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    from vulkan_pt.commands import bench, chi2, render

    render.register(sub)
    bench.register(sub)
    chi2.register(sub)
    try:
        from reference import cli as reference_cli
    except ImportError:  # the Mitsuba side is optional for rendering alone
        reference_cli = None
    if reference_cli is not None and hasattr(reference_cli, "register"):
        reference_cli.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.handler
    try:
        return int(handler(args) or 0)
    except InputError as e:
        print(f"vpt {args.command}: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except DeviceError as e:
        print(f"vpt {args.command}: error: {e}", file=sys.stderr)
        return EXIT_NO_DEVICE
    except KeyboardInterrupt:
        return 130


def write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


if __name__ == "__main__":
    sys.exit(main())
