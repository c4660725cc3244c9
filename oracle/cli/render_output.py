"""What `vpt render` writes: the EXR with its provenance attributes and per-pixel layers
(albedo, normal, the shader's invalid-sample counts) beside a PNG preview, and the denoised
pair with the same provenance."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from oracle.executor.provenance import exr_attributes
from oracle.imageio import write_exr, write_png_preview
from scenes.settings import RenderSettings
from vulkan_pt.renderer import PassOptions, Renderer


def provenance(scene: Path, settings: RenderSettings, options: PassOptions,
               renderer: Renderer) -> dict[str, str]:
    """The EXR attributes that make an image reproducible: scene, settings, pass options, seed,
    samples and the device, with the source revision and project version every output records
    (oracle/executor/provenance.py)."""
    return exr_attributes(
        scene=str(scene),
        settings=json.dumps(settings.to_json(), sort_keys=True),
        options=json.dumps({"max_clamp": options.max_clamp, "sampler": options.sampler}),
        seed=str(settings.seed),
        spp=str(renderer.sample_count),
        device=renderer.context.device_name,
    )


def write_render(out: Path, renderer: Renderer, header: dict[str, str]) -> np.ndarray:
    """``out`` (RGB and the layers) and its .png preview; returns the image written."""
    image = renderer.accumulation()
    write_exr(out, image, header, extra_channels={
        "albedo": renderer.albedo(),
        "normal": renderer.normal(),
        "invalid_samples": renderer.invalid_sample_counts(),
    })
    write_png_preview(out.with_suffix(".png"), image)
    return image


def write_denoised(out: Path, image: np.ndarray, header: dict[str, str]) -> Path:
    """``SCENE.denoised.exr`` beside ``out`` and its .png preview; returns the EXR's path."""
    path = out.with_name(out.stem + ".denoised.exr")
    write_exr(path, image, header)
    write_png_preview(path.with_suffix(".png"), image)
    return path
