"""Fixtures a test module opts into with ``pytestmark = pytest.mark.usefixtures(NAME)`` after
importing them (tests/reference/ uses the same one for every test through its conftest)."""

from __future__ import annotations

import pytest


@pytest.fixture
def isolated_reference_cache(tmp_path, monkeypatch):
    """Never read or write the user's reference cache from a test."""
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "vpt-cache"))
