"""The loader checks (oracle/verdicts/loader/checks.py) pass on the clean loader, and the runner
(oracle/verdicts/loader/runner.py) runs them against the copy it is given, not the installed
package. That they reject the catalogue's defects is tests/oracle/catalogues/test_loader.py's."""

from __future__ import annotations

import pytest

from oracle.catalogues.loader import mutated_scenes
from oracle.verdicts.image.mutants import run_loader_checks
from oracle.verdicts.loader.checks import CHECKS, run_check


@pytest.mark.parametrize("name", [c for c in CHECKS if not c.startswith("rosetta:")])
def test_the_clean_loader_passes_each_loader_check(name):
    outcome = run_check(name)
    assert outcome.passed, outcome.note


def test_the_runner_imports_the_copy_not_the_installed_package():
    """A copy whose loader refuses everything must fail a check: were the installed package
    imported instead, it would pass."""
    with mutated_scenes() as parent:
        loader = parent / "scenes" / "gltf" / "loader.py"
        text = loader.read_text().replace('    path = Path(path)\n',
                                          '    raise InputError(path, "planted")\n', 1)
        loader.write_text(text)
        outcome = run_loader_checks(parent, ["camera_yfov"])["camera_yfov"]
    assert not outcome["passed"] and "planted" in outcome["note"]
