"""Paths of the checkout the tests run from (the tests need a checkout; the package does not)."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SCENES = REPO / "scenes"
SCRIPTS = REPO / "scripts"
