"""The one cache root: every kind of cached result follows $VPT_CACHE_DIR alike."""

from __future__ import annotations

from pathlib import Path

from reference.ground_truth import default_cache_dir
from vpt_common.cache import cache_root
from vulkan_pt.shader_compiler import cache_dir as spirv_cache_dir


def test_every_cache_kind_lives_under_vpt_cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path))
    assert cache_root() == tmp_path
    assert default_cache_dir() == tmp_path / "reference"
    assert spirv_cache_dir() == tmp_path / "spirv"


def test_unset_or_empty_means_the_home_cache(monkeypatch):
    home = Path.home() / ".cache" / "vpt"
    monkeypatch.delenv("VPT_CACHE_DIR", raising=False)
    assert cache_root() == home
    monkeypatch.setenv("VPT_CACHE_DIR", "")
    assert cache_root() == home and spirv_cache_dir() == home / "spirv"
