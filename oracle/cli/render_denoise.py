"""`vpt render --denoise`: OIDN beside the progressive render (vulkan_pt.denoise.Denoiser) —
optionally every N samples while it runs, always once on the final image."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vulkan_pt.renderer import Renderer


class RenderDenoiser:
    """Drives one Denoiser for one renderer: ``on_batch`` is the render loop's callback (None
    when only the final image is denoised), ``final()`` denoises the finished accumulation and
    returns the denoised image, uploaded to the renderer as well."""

    def __init__(self, renderer: Renderer, every: int) -> None:
        from vulkan_pt.denoise import Denoiser

        self.renderer = renderer
        self.denoiser = Denoiser(
            readback=lambda: (renderer.accumulation(), renderer.albedo(), renderer.normal()),
            upload=renderer.upload_denoised,
            auto_every=every or None,
        )
        self.on_batch: Callable[[int], None] | None = self._on_batch if every else None

    def _on_batch(self, total: int) -> None:
        self.denoiser.notify_samples(total)
        self.denoiser.poll()

    def final(self) -> np.ndarray:
        self.denoiser.wait()  # an in-flight intermediate result first
        self.denoiser.request()
        self.denoiser.wait()
        return self.renderer.denoised()
