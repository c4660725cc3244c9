"""`vpt`: the parser of all commands and the one place that turns errors into exit codes.

Every failure the user can cause is one line on stderr, ``vpt COMMAND: error: ...``, and an
exit code: 2 bad input (files, options, output paths), 3 a machine that cannot run the command
(a cluster whose workers refuse or keep failing a replicate job among them), 130 an interrupt
(Ctrl-C; outputs are written atomically, so none is left half-written).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable
from typing import NoReturn

from oracle.cli import (
    bench,
    calibrate,
    checks,
    chi2,
    converge,
    coverage,
    export_corpus,
    levels,
    mitsuba,
    mutants,
    references,
    render,
    report,
    stress,
    validate,
)
from oracle.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_CANNOT_RUN,
    EXIT_INTERRUPTED,
    MissingDependencyError,
    close_executors,
)
from oracle.executor.executors import JobError
from oracle.executor.provenance import ProvenanceMismatchError
from scenes.errors import InputError, SceneNotice
from vulkan_pt.errors import DeviceError

COMMANDS = (render, bench, chi2, checks, mitsuba, validate, calibrate, mutants, coverage,
            converge, report, stress, levels, export_corpus, references)


class OneLineErrorParser(argparse.ArgumentParser):
    """argparse's errors as one line (its default adds the usage text) with exit code 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def one_line(message: str) -> str:
    """Control characters (a newline in a file name, an escape sequence) shown escaped, so a
    message is always exactly one line and cannot drive the terminal."""
    return "".join(
        c if c.isprintable() or c == " " else c.encode("unicode_escape").decode("ascii")
        for c in message
    )


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineErrorParser(
        prog="vpt",
        description="Vulkan ray-tracing reference-view path tracer and its Mitsuba 3 oracle",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.register(sub)
    return parser


def _fail(command: str, message: str) -> None:
    print(f"vpt {command}: error: {one_line(message)}", file=sys.stderr)


def _warning_printer(command: str) -> Callable[..., None]:
    """Warnings (ignored glTF content, what the loader assumed) as one line each, like errors."""

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        kind = "notice" if issubclass(category, SceneNotice) else "warning"
        print(f"vpt {command}: {kind}: {one_line(str(message))}", file=sys.stderr)

    return show


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.handler
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.showwarning = _warning_printer(args.command)
            return int(handler(args) or 0)
    except InputError as e:
        _fail(args.command, str(e))
        return EXIT_BAD_INPUT
    except (DeviceError, MissingDependencyError, ProvenanceMismatchError, JobError) as e:
        _fail(args.command, str(e))
        return EXIT_CANNOT_RUN
    except KeyboardInterrupt:
        _fail(args.command, "interrupted; no output was left half-written")
        return EXIT_INTERRUPTED
    finally:
        close_executors()


if __name__ == "__main__":
    sys.exit(main())
