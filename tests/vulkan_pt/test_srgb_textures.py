"""Colour textures are decoded from sRGB on the host, exactly, because lavapipe's sRGB formats
are not: `vpt validate` found the 0.3 % error on `instances` (a directly seen textured emitter,
p = 4e-5 against Mitsuba) and the same check passes with the host decode."""

from __future__ import annotations

import numpy as np
import pytest

from oracle.verdicts.image.validate import (
    SUITE_ALPHA,
    ValidateOptions,
    corpus,
    scene_alpha,
    validate_scene,
)
from tests.helpers.paths import SCENES
from vulkan_pt import gpu_scene


def test_decode_is_the_exact_srgb_eotf():
    px = np.array([[[0, 51, 128, 128], [255, 10, 200, 0]]], dtype=np.uint8)
    lin = gpu_scene.srgb_texels_to_linear(px)
    assert lin.dtype == np.float32 and lin.shape == (1, 2, 4)
    assert lin[0, 0, 0] == 0.0 and lin[0, 1, 0] == 1.0
    assert lin[0, 0, 2] == pytest.approx(0.2158605, rel=1e-6)  # ((128/255 + .055)/1.055)^2.4
    assert lin[0, 0, 1] == pytest.approx(0.0331048, rel=1e-5)
    assert lin[0, 1, 1] == pytest.approx(10 / 255 / 12.92, rel=1e-6)  # the linear toe
    assert lin[0, 0, 3] == pytest.approx(128 / 255) and lin[0, 1, 3] == 0.0  # alpha is linear


def test_the_hardware_srgb_decode_is_caught_by_validate(monkeypatch, tmp_path):
    """The companion: uploading colour textures as R8G8B8A8_SRGB (the driver decodes) fails the
    same check on lavapipe."""
    from vulkan_pt.renderer import open_context

    def hardware_srgb(device_scene, tex):
        return device_scene.add_texture(np.ascontiguousarray(tex.pixels, dtype=np.uint8),
                                        tex.srgb, tex.wrap_s, tex.wrap_t)

    monkeypatch.setattr(gpu_scene, "upload_texture", hardware_srgb)
    alpha = scene_alpha(SUITE_ALPHA, len(corpus()))
    report = validate_scene(SCENES / "instances.json", alpha,
                            ValidateOptions(cache_dir=tmp_path), open_context("lavapipe"))
    assert not report.passed
