"""OIDN denoising (pyoidn, CPU device, "RT" filter, HDR, albedo + normal aux).

``Denoiser`` runs it asynchronously beside a progressive render: the render loop calls
``poll()`` once per frame, so ``readback`` and ``upload`` always run on the caller's thread
(where the GPU resources live) and only the filter itself runs on a worker thread.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from enum import Enum

import numpy as np

Images = tuple[np.ndarray, np.ndarray, np.ndarray]  # color, albedo, normal: (H, W, 3) float32


def _prepare(color: np.ndarray, albedo: np.ndarray, normal: np.ndarray) -> Images:
    """Own float32 copies in OIDN's documented ranges; the caller's arrays are never touched."""
    color = np.asarray(color)
    if color.ndim != 3 or color.shape[2] != 3 or min(color.shape[:2]) == 0:
        raise ValueError(f"color must be (H, W, 3), got {color.shape}")
    for name, aux in (("albedo", albedo), ("normal", normal)):
        if np.shape(aux) != color.shape:
            raise ValueError(f"{name} shape {np.shape(aux)} != color shape {color.shape}")
    # HDR colour must be finite and non-negative: a NaN would smear over the filter's footprint.
    c = np.nan_to_num(np.asarray(color, dtype=np.float32), nan=0.0, posinf=0.0, neginf=0.0)
    a = np.nan_to_num(np.asarray(albedo, dtype=np.float32), nan=0.0, posinf=0.0, neginf=0.0)
    n = np.nan_to_num(np.asarray(normal, dtype=np.float32), nan=0.0, posinf=0.0, neginf=0.0)
    return (
        np.ascontiguousarray(np.maximum(c, 0.0)),
        np.ascontiguousarray(np.clip(a, 0.0, 1.0)),
        np.ascontiguousarray(np.clip(n, -1.0, 1.0)),
    )


def _run_filter(images: Images) -> np.ndarray:
    import pyoidn

    color, albedo, normal = images
    # pyoidn's convenience call uses a cached CPU device for NumPy inputs.
    return pyoidn.denoise(color, albedo, normal, hdr=True, filter_type=pyoidn.OIDN_FILTER_TYPE_RT)


def denoise(color: np.ndarray, albedo: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Denoised (H, W, 3) float32 copy of ``color``, guided by albedo and normal."""
    return _run_filter(_prepare(color, albedo, normal))


class DenoiserState(Enum):
    IDLE = "idle"
    READBACK_PENDING = "readback_pending"
    PROCESSING = "processing"
    UPLOAD_PENDING = "upload_pending"


class Denoiser:
    """IDLE -> READBACK_PENDING -> PROCESSING -> UPLOAD_PENDING -> IDLE, one step per ``poll()``.

    A ``request()`` made while busy is remembered and starts on the first poll back in IDLE, so
    the final image of a render is never left undenoised.
    """

    def __init__(
        self,
        readback: Callable[[], Images],
        upload: Callable[[np.ndarray], None],
        auto_every: int | None = None,
    ) -> None:
        if auto_every is not None and auto_every < 1:
            raise ValueError(f"auto_every must be >= 1 or None, got {auto_every}")
        self._readback = readback
        self._upload = upload
        self.auto_every = auto_every
        self.state = DenoiserState.IDLE
        self.result: np.ndarray | None = None  # the last denoised image
        self.completed = 0  # number of finished denoises
        self._pending = False
        self._last_spp = 0
        self._thread: threading.Thread | None = None
        self._output: np.ndarray | None = None
        self._error: BaseException | None = None

    @property
    def busy(self) -> bool:
        return self.state != DenoiserState.IDLE or self._pending

    def request(self) -> bool:
        """Ask for a denoise; True if it starts now, False if queued behind the current one."""
        if self.state == DenoiserState.IDLE:
            self.state = DenoiserState.READBACK_PENDING
            return True
        self._pending = True
        return False

    def notify_samples(self, total_spp: int) -> None:
        """Request automatically each time ``total_spp`` crosses a multiple of ``auto_every``."""
        if self.auto_every is not None and total_spp // self.auto_every > (
            self._last_spp // self.auto_every
        ):
            self.request()
        self._last_spp = total_spp

    def poll(self) -> DenoiserState:
        """Advance at most one step, never blocking; returns the new state.

        A failure of ``readback`` or of the filter is re-raised here, back in IDLE.
        """
        state = self.state
        if state == DenoiserState.IDLE:
            if self._pending:
                self._pending = False
                self.state = DenoiserState.READBACK_PENDING
        elif state == DenoiserState.READBACK_PENDING:
            try:
                images = _prepare(*self._readback())  # copies: the renderer reuses its buffers
            except BaseException:
                self.state = DenoiserState.IDLE
                raise
            self._output, self._error = None, None
            self._thread = threading.Thread(
                target=self._work, args=(images,), name="oidn-denoise", daemon=True
            )
            self.state = DenoiserState.PROCESSING
            self._thread.start()
        elif state == DenoiserState.PROCESSING:
            assert self._thread is not None
            if not self._thread.is_alive():
                self._thread.join()
                self._thread = None
                if self._error is not None:
                    error, self._error = self._error, None
                    self.state = DenoiserState.IDLE
                    raise error
                self.state = DenoiserState.UPLOAD_PENDING
        elif state == DenoiserState.UPLOAD_PENDING:
            assert self._output is not None
            self.result = self._output
            self._upload(self.result)
            self.completed += 1
            self.state = DenoiserState.IDLE
        return self.state

    def wait(self, timeout: float | None = None) -> np.ndarray | None:
        """Drive the state machine (queued requests included) to IDLE; returns ``result``."""
        while self.busy:
            if self.state == DenoiserState.PROCESSING and self._thread is not None:
                self._thread.join(timeout)
                if self._thread.is_alive():
                    raise TimeoutError(f"denoise still running after {timeout} s")
            self.poll()
        return self.result

    def _work(self, images: Images) -> None:
        try:
            self._output = _run_filter(images)
        except BaseException as exc:  # handed to the polling thread
            self._error = exc
