"""The one list of the project's packages (vpt_common/packages.py) is the project's: every
top-level folder that is a Python package, except the tests, and the packages the wheel ships
(pyproject.toml, which cannot import it)."""

from __future__ import annotations

import tomllib

from tests.helpers.paths import REPO
from vpt_common.packages import PROJECT_PACKAGES


def test_the_list_is_the_package_folders():
    folders = {p.name for p in REPO.iterdir() if (p / "__init__.py").is_file()} - {"tests"}
    assert sorted(PROJECT_PACKAGES) == sorted(folders)
    assert len(set(PROJECT_PACKAGES)) == len(PROJECT_PACKAGES)


def test_the_wheel_ships_the_listed_packages():
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert sorted(pyproject["tool"]["scikit-build"]["wheel"]["packages"]) == sorted(
        PROJECT_PACKAGES)
