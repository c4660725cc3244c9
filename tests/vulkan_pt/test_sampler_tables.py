"""Sobol' table against scipy, and void-and-cluster blue noise properties."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import qmc

from vulkan_pt.sampler import blue_noise as bn
from vulkan_pt.sampler.sobol_table import (
    sobol_direction_numbers,
    sobol_points_uint32,
    sobol_table_bytes,
)


@pytest.fixture(scope="module")
def v() -> np.ndarray:
    return sobol_direction_numbers(128, 32)


def _scipy_sobol() -> qmc.Sobol:
    return qmc.Sobol(d=128, scramble=False, bits=32)


def test_sobol_shape_and_bytes(v: np.ndarray) -> None:
    assert v.shape == (128, 32) and v.dtype == np.uint32
    b = sobol_table_bytes()
    assert len(b) == 128 * 32 * 4
    assert np.array_equal(np.frombuffer(b, dtype="<u4").reshape(128, 32), v)
    # Dimension 0 is van der Corput: bit k maps to 2^(31-k).
    assert np.array_equal(v[0], np.uint32(1) << (31 - np.arange(32, dtype=np.uint32)))


def test_sobol_direction_numbers_match_scipy_internal(v: np.ndarray) -> None:
    # With bits <= 32 scipy stores its direction numbers as uint32, left-aligned like ours.
    assert np.array_equal(_scipy_sobol()._sv, v)


def test_sobol_points_match_scipy(v: np.ndarray) -> None:
    ours = sobol_points_uint32(v, 1024)
    # scipy scales by 2**-32; k·2**-32 is exact in float64, so round() recovers k exactly.
    ref = np.round(_scipy_sobol().random(1024) * 2.0**32).astype(np.uint64)
    assert np.array_equal(ours.astype(np.uint64), ref)


def test_sobol_points_high_indices_match_scipy(v: np.ndarray) -> None:
    # Straddle 2**24 so gray(n) sets high bits; scipy's fast_forward is O(n), so not 2**32
    # (the full 32 columns are already checked against scipy's _sv above).
    start = 2**24 - 32
    s = _scipy_sobol()
    s.fast_forward(start)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = np.round(s.random(64) * 2.0**32).astype(np.uint64)
    assert np.array_equal(sobol_points_uint32(v, 64, start=start).astype(np.uint64), ref)


def _radial_lowfreq_energy(img: np.ndarray, frac: float = 0.1) -> float:
    n = img.shape[0]
    f = np.fft.fftfreq(n)
    r = np.hypot(*np.meshgrid(f, f, indexing="ij"))
    p = np.abs(np.fft.fft2(img - img.mean())) ** 2
    bins = np.round(r * n).astype(int)
    radial = np.bincount(bins.ravel(), p.ravel()) / np.maximum(np.bincount(bins.ravel()), 1)
    hi = max(2, int(np.ceil(frac * bins.max())))
    return float(radial[1 : hi + 1].mean())  # skip DC


@pytest.fixture
def cache_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path))
    return tmp_path


@pytest.fixture(scope="module")
def tex128() -> np.ndarray:
    return bn.generate_blue_noise(128, 0)


def test_blue_noise_is_permutation(tex128: np.ndarray) -> None:
    assert tex128.shape == (128, 128) and tex128.dtype == np.uint32
    assert np.array_equal(np.sort(tex128.ravel()), np.arange(128 * 128, dtype=np.uint32))


def test_blue_noise_spectrum(tex128: np.ndarray) -> None:
    blue = _radial_lowfreq_energy(tex128.astype(np.float64))
    white = _radial_lowfreq_energy(
        np.random.default_rng(7).permutation(tex128.ravel()).reshape(128, 128).astype(float)
    )
    assert blue < 0.2 * white
    # Thresholded masks (what a per-pixel sample offset really sees) must be blue too.
    for level in (0.1, 0.5):
        mask = (tex128 < level * tex128.size).astype(np.float64)
        wmask = np.random.default_rng(3).permutation(mask.ravel()).reshape(mask.shape)
        assert _radial_lowfreq_energy(mask) < 0.2 * _radial_lowfreq_energy(wmask)


def test_blue_noise_deterministic(tex128: np.ndarray) -> None:
    assert np.array_equal(bn.generate_blue_noise(128, 0), tex128)
    a, b = bn.generate_blue_noise(32, 1), bn.generate_blue_noise(32, 2)
    assert not np.array_equal(a, b)


def test_blue_noise_cache_round_trip(cache_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    tex = bn.blue_noise_texture(32, 5)
    files = list(cache_dir.glob("*.npy"))
    assert len(files) == 1 and f"v{bn.BLUE_NOISE_VERSION}" in files[0].name
    assert np.array_equal(np.load(files[0]), tex)

    def _fail(*_args: object, **_kwargs: object) -> np.ndarray:
        raise AssertionError("regenerated despite cache")

    monkeypatch.setattr(bn, "generate_blue_noise", _fail)
    assert np.array_equal(bn.blue_noise_texture(32, 5), tex)


def test_blue_noise_offsets_stratified() -> None:
    n = 64 * 64
    tex = np.random.default_rng(0).permutation(n).astype(np.uint32).reshape(64, 64)
    off = bn.blue_noise_offsets_u32(tex)
    assert off.dtype == np.uint32 and off.shape == tex.shape
    expected = ((tex.astype(np.float64) + 0.5) / n * 2.0**32).astype(np.uint64)
    assert np.array_equal(off.astype(np.uint64), expected)
    # Exactly one offset per stratum [i/N, (i+1)/N) of the 32-bit range.
    strata = (off.astype(np.uint64) * np.uint64(n)) >> np.uint64(32)
    assert np.array_equal(np.sort(strata.ravel()), np.arange(n, dtype=np.uint64))
