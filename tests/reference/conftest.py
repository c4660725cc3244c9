"""Shared setup for the reference tests: Mitsuba's variant is set before any test module runs."""

from __future__ import annotations

import pytest

from reference.mitsuba_env import init_mitsuba

VARIANT = init_mitsuba()


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path, monkeypatch):
    """Never read or write the user's reference cache from a test."""
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "vpt-cache"))
