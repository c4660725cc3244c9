"""Runs loader checks against a (mutated) copy of the ``scenes`` package, in a process of its own:
``python -m oracle.verdicts.loader.runner COPY_PARENT CHECK ...`` prints one JSON line per check.

The copy is named explicitly (COPY_PARENT), and this process is the isolation: the copy's modules
import one another as ``scenes.*`` (absolute imports, as the installed package's do), so it can
only run under the name ``scenes``, and one interpreter holds one ``scenes``. No library code
swaps it: this process exists to run the copy, chooses once where ``scenes`` comes from, before
anything imports it, and refuses to start otherwise. The copy must win over the installed
package for every submodule, and an editable install resolves known module names with a finder
of its own ahead of ``sys.path``: so a finder placed first on ``sys.meta_path`` answers every
``scenes`` import from the copy.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import json
import sys
from collections.abc import Sequence
from importlib.machinery import ModuleSpec
from types import ModuleType


class _CopyFinder(importlib.abc.MetaPathFinder):
    def __init__(self, parent: str) -> None:
        self.parent = parent

    def find_spec(self, fullname: str, path: Sequence[str] | None = None,
                  target: ModuleType | None = None) -> ModuleSpec | None:
        if fullname == "scenes":
            return importlib.machinery.PathFinder.find_spec(fullname, [self.parent])
        if fullname.startswith("scenes."):
            return importlib.machinery.PathFinder.find_spec(fullname, path)
        return None


def main(argv: list[str]) -> int:
    parent, *names = argv
    if "scenes" in sys.modules:
        raise RuntimeError("scenes was imported before the copy's finder was installed")
    sys.meta_path.insert(0, _CopyFinder(parent))
    import warnings

    warnings.simplefilter("ignore")  # the loader's notices are not the checks' output
    from oracle.verdicts.loader.checks import run_check

    for name in names:
        outcome = run_check(name)
        print(json.dumps({"check": name, "passed": outcome.passed, "note": outcome.note}),
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
