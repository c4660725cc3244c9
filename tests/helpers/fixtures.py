"""Fixtures a test module opts into with ``pytestmark = pytest.mark.usefixtures(NAME)`` after
importing them (tests/reference/ uses the same one for every test through its conftest)."""

from __future__ import annotations

import pytest


@pytest.fixture
def isolated_reference_cache(tmp_path, monkeypatch):
    """Never read or write the user's reference cache from a test."""
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "vpt-cache"))


@pytest.fixture(scope="session")
def verdict_reference_cache(tmp_path_factory):
    """One reference cache for every test that renders verdicts on corpus scenes at their CI
    budgets (validate, the catalogue, --shader-dir, the report): its entries are addressed by
    what they render (scene content, settings, seeds, Mitsuba version), so a hit is the render
    a miss would make and each reference is rendered once per session instead of once per
    module. Never the user's cache; tests of the cache itself keep their own."""
    return tmp_path_factory.mktemp("verdict-reference-cache")
