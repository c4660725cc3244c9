"""Shared setup for the reference tests: Mitsuba's variant is set before any test module runs,
and no test touches the user's reference cache."""

from __future__ import annotations

import pytest

from reference.mitsuba_env import init_mitsuba

VARIANT = init_mitsuba()


@pytest.fixture(autouse=True)
def _isolated_cache(isolated_reference_cache):
    """Every test here: see tests.helpers.fixtures.isolated_reference_cache."""
