"""`vpt`: the parser of all commands and the one place that turns errors into exit codes."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from oracle.cli import bench, calibrate, chi2, mitsuba, mutants, render, validate
from oracle.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_CANNOT_RUN,
    MissingDependencyError,
)
from scenes.errors import InputError
from vulkan_pt.errors import DeviceError

COMMANDS = (render, bench, chi2, mitsuba, validate, calibrate, mutants)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vpt",
        description="Vulkan ray-tracing reference-view path tracer and its Mitsuba 3 oracle",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.register(sub)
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
    except (DeviceError, MissingDependencyError) as e:
        print(f"vpt {args.command}: error: {e}", file=sys.stderr)
        return EXIT_CANNOT_RUN
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
