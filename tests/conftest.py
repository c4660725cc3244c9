"""Fixtures shared across the test tree (each built only when a test asks for it): the lavapipe
context and the scenes that many Vulkan tests render."""

from __future__ import annotations

import pytest

from scenes import load_scene
from tests.helpers.paths import SCENES
from tests.helpers.timeouts import VERDICT_TIMEOUT_S

# Fixtures any module may request or opt into (tests.helpers.fixtures).
pytest_plugins = ["tests.helpers.fixtures"]


# Markers whose tests are in the slow tier whatever else they are: `make test-fast` (-m "not
# slow") leaves them out, `make test` (CI) runs everything.
SLOW_TIER = ("verdict", "catalogue", "stress", "slow")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Tests marked ``verdict`` get the long hang guard (tests/helpers/timeouts.py); every test
    of the slow tier is marked ``slow``, so one marker selects the fast tier."""
    for item in items:
        if item.get_closest_marker("verdict") is not None:
            item.add_marker(pytest.mark.timeout(VERDICT_TIMEOUT_S))
        if any(item.get_closest_marker(m) is not None for m in SLOW_TIER):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def vk_context():
    from vulkan_pt import _core

    return _core.Context("lavapipe", False)


@pytest.fixture(scope="session")
def cornell():
    return load_scene(SCENES / "cornell.json")


@pytest.fixture(scope="session")
def default_scene():
    return load_scene(SCENES / "default.json")
