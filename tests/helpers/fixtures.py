"""Fixtures a test module opts into with ``pytestmark = pytest.mark.usefixtures(NAME)`` after
importing them (tests/reference/ uses the same one for every test through its conftest)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# A folder that outlives the run (`make test` and .ci/run name one under the user's cache).
PERSISTENT_CACHE_ENV = "VPT_TEST_REFERENCE_CACHE"


@pytest.fixture
def isolated_reference_cache(tmp_path, monkeypatch):
    """Never read or write the user's reference cache from a test."""
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "vpt-cache"))


@pytest.fixture(scope="session")
def verdict_reference_cache(tmp_path_factory) -> Path:
    """One reference cache for every test that renders verdicts on corpus scenes at their CI
    budgets (validate, the catalogue, --shader-dir, the report), so each reference renders once
    per session instead of once per module; and, where ``$VPT_TEST_REFERENCE_CACHE`` names a
    folder, once across sessions (CI runs), else a fresh temporary folder.

    Sharing it across runs is safe because an entry is addressed by everything that decides
    its images (reference.ground_truth.cache_key): the scene's content (every file it read, and
    the loaded model), the settings with the seed, the replicate count, Mitsuba's version and
    variant, the exporter's version and a digest of the reference sources. A hit is therefore
    a render of exactly the request a miss would render, with the same code; it differs from a
    fresh one only as two fresh renders do, in float32 rounding (Mitsuba's LLVM threads add a
    pixel's samples in no fixed order), which is what a session-long cache already accepts.
    An edit to a scene or to the reference code misses and renders anew, and the stale entry
    is never read again (delete the folder to reclaim it). Entries are written atomically (a
    torn one is re-rendered), so two runs may share the folder. It is never the user's own
    cache (``$VPT_CACHE_DIR``), and tests of the cache itself keep their own temporary ones."""
    named = os.environ.get(PERSISTENT_CACHE_ENV)
    if named:
        path = Path(named).expanduser()
        path.mkdir(parents=True, exist_ok=True)
        return path
    return tmp_path_factory.mktemp("verdict-reference-cache")
