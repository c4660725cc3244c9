"""OIDN denoising: it helps on a noisy flat image, and the async state machine runs in order."""

from __future__ import annotations

import time

import numpy as np
import pytest

from vulkan_pt.denoise import Denoiser, DenoiserState, denoise

TRUTH = np.float32(0.5)


def _noisy(seed: int = 3, shape: tuple[int, int] = (64, 64)) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    color = np.maximum(TRUTH + rng.normal(0.0, 0.15, (*shape, 3)), 0.0).astype(np.float32)
    albedo = np.full((*shape, 3), 0.8, dtype=np.float32)
    normal = np.zeros((*shape, 3), dtype=np.float32)
    normal[..., 2] = 1.0
    return color, albedo, normal


def _mse(image: np.ndarray) -> float:
    return float(np.mean((image.astype(np.float64) - TRUTH) ** 2))


def test_denoise_reduces_error_and_leaves_input_alone() -> None:
    color, albedo, normal = _noisy()
    before = color.copy()
    out = denoise(color, albedo, normal)
    assert out.shape == color.shape and out.dtype == np.float32
    assert np.all(np.isfinite(out))
    assert _mse(out) < 0.1 * _mse(color)
    np.testing.assert_array_equal(color, before)


def test_denoise_sanitises_nan_and_checks_shapes() -> None:
    color, albedo, normal = _noisy(shape=(16, 16))
    color[3, 4] = np.nan
    out = denoise(color, albedo, normal)
    assert np.all(np.isfinite(out))
    assert np.isnan(color[3, 4]).all()  # the caller's image keeps its NaN
    with pytest.raises(ValueError, match="albedo"):
        denoise(color, albedo[:8], normal)


class _Harness:
    """Fake renderer: counts readbacks and collects uploads."""

    def __init__(self) -> None:
        self.images = _noisy(shape=(32, 32))
        self.readbacks = 0
        self.uploads: list[np.ndarray] = []

    def readback(self) -> tuple[np.ndarray, ...]:
        self.readbacks += 1
        return self.images

    def upload(self, image: np.ndarray) -> None:
        self.uploads.append(image)


def _drive(den: Denoiser, timeout: float = 30.0) -> list[DenoiserState]:
    """Poll until IDLE, recording each distinct state."""
    seen = [den.state]
    deadline = time.monotonic() + timeout
    while True:
        state = den.poll()
        if state != seen[-1]:
            seen.append(state)
        if state == DenoiserState.IDLE:
            return seen
        assert time.monotonic() < deadline, f"stuck in {state}"
        time.sleep(0.001)


def test_state_machine_goes_through_all_states_in_order() -> None:
    h = _Harness()
    den = Denoiser(h.readback, h.upload)
    assert den.state == DenoiserState.IDLE and den.result is None
    assert den.poll() == DenoiserState.IDLE  # nothing requested: nothing happens
    assert den.request()
    assert den.state == DenoiserState.READBACK_PENDING and h.readbacks == 0

    assert _drive(den) == [
        DenoiserState.READBACK_PENDING,
        DenoiserState.PROCESSING,
        DenoiserState.UPLOAD_PENDING,
        DenoiserState.IDLE,
    ]
    assert h.readbacks == 1 and len(h.uploads) == 1
    assert den.result is h.uploads[0] and den.completed == 1
    assert _mse(den.result) < 0.1 * _mse(h.images[0])


def test_upload_happens_on_poll_not_on_worker() -> None:
    h = _Harness()
    den = Denoiser(h.readback, h.upload)
    den.request()
    den.poll()  # readback, worker starts
    assert den.state == DenoiserState.PROCESSING
    den._thread.join()  # type: ignore[union-attr]  # the filter is done ...
    assert h.uploads == []  # ... but nothing is uploaded until the owner polls
    assert den.poll() == DenoiserState.UPLOAD_PENDING
    assert den.poll() == DenoiserState.IDLE and len(h.uploads) == 1


def test_auto_every_and_queued_requests() -> None:
    h = _Harness()
    den = Denoiser(h.readback, h.upload, auto_every=64)
    den.notify_samples(32)
    assert den.state == DenoiserState.IDLE
    den.notify_samples(64)  # crosses 64
    assert den.state == DenoiserState.READBACK_PENDING
    den.poll()
    den.notify_samples(200)  # crosses 128 (and 192) while busy: queued once
    assert den.busy and not den.request()
    den.notify_samples(210)  # no new multiple
    assert den.wait(timeout=30.0) is den.result
    assert den.state == DenoiserState.IDLE and not den.busy
    assert h.readbacks == 2 and len(h.uploads) == 2


def test_failures_are_raised_on_poll_and_return_to_idle(monkeypatch: pytest.MonkeyPatch) -> None:
    bad_shapes = (np.ones((4, 4, 3)), np.ones((4, 4, 3)), np.ones((4, 5, 3)))
    den = Denoiser(lambda: bad_shapes, lambda _: None)
    den.request()
    with pytest.raises(ValueError, match="normal"):
        den.poll()  # bad shapes are caught at readback, before any thread starts
    assert den.state == DenoiserState.IDLE

    def broken_filter(images: object) -> np.ndarray:
        raise RuntimeError("OIDN exploded")

    monkeypatch.setattr("vulkan_pt.denoise._run_filter", broken_filter)
    uploads: list[np.ndarray] = []
    den = Denoiser(lambda: _noisy(shape=(8, 8)), uploads.append)
    den.request()
    with pytest.raises(RuntimeError, match="OIDN exploded"):
        den.wait(timeout=30.0)
    assert den.state == DenoiserState.IDLE and uploads == [] and den.result is None

    with pytest.raises(ValueError, match="auto_every"):
        Denoiser(lambda: _noisy(), lambda _: None, auto_every=0)
