"""The bounds of the CLI's numeric options, and the checks that name the option that broke one.

Sizes are bounded by memory, not by patience: spp only costs time, so its bound is generous;
image size and replicates decide how much both renderers hold at once, so theirs are tight.
"""

from __future__ import annotations

import math
from pathlib import Path

from scenes.errors import InputError

MAX_SIDE = 16384  # one image side (a Vulkan image dimension every device supports)
# Pixels of one image: 4096 x 4096. The Vulkan pass keeps ~5 float32 RGBA images of that size
# (accumulation, albedo, normal, denoised, staging), 1.3 GiB; 16384 x 16384 would be 20 GiB.
MAX_PIXELS = 1 << 24
MAX_SPP = 1 << 24  # samples per pixel (and per replicate); the sample index is 32-bit
MAX_BOUNCES = 64
MAX_SEED = 2**32 - 1  # the shaders' seed is a uint32
MIN_REPLICATES = 2  # a variance estimate needs two
MAX_REPLICATES = 256
# Replicates x pixels: the reference keeps every replicate image in float64 (and a float32 copy
# of the stack), ~60 bytes per replicate-pixel, so 2^25 is ~2 GiB (8 x 2048^2, 32 x 1024^2).
MAX_REPLICATE_PIXELS = 1 << 25
MAX_BENCH_TRIANGLES = 1 << 24  # the BLAS benchmark's sphere; ~1 GiB of vertices and indices
# Samples per chi-square grid point: fewer than 10^4 leave most of the 40 x 64 cells below the
# pooling threshold (expected count 5); the upper bound keeps the sample buffers near 2 GiB.
MIN_CHI2_SAMPLES = 10_000
MAX_CHI2_SAMPLES = 1 << 26


def check_int(
    option: str, value: int, low: int, high: int, subject: Path | str | None = None
) -> None:
    """``low <= value <= high`` or an InputError naming ``option`` (and ``subject``, a file)."""
    if not low <= value <= high:
        raise InputError(subject, f"{option} {value} is outside {low}..{high}")


def check_image_size(
    width: int,
    height: int,
    subject: Path | str | None = None,
    options: tuple[str, str] = ("--width", "--height"),
) -> None:
    """Each side in 1..MAX_SIDE and at most MAX_PIXELS in all; ``options`` name the two sides."""
    check_int(options[0], width, 1, MAX_SIDE, subject)
    check_int(options[1], height, 1, MAX_SIDE, subject)
    if width * height > MAX_PIXELS:
        raise InputError(
            subject,
            f"{'/'.join(dict.fromkeys(options))} {width}x{height} is {width * height} pixels, more "
            f"than the limit of {MAX_PIXELS} (4096x4096): refused, both renderers would hold "
            "several images of that size",
        )


def check_replicates(replicates: int, width: int, height: int) -> None:
    check_int("--replicates", replicates, MIN_REPLICATES, MAX_REPLICATES)
    if replicates * width * height > MAX_REPLICATE_PIXELS:
        raise InputError(
            None,
            f"--replicates {replicates} at {width}x{height} keeps {replicates * width * height} "
            f"replicate pixels in memory, more than the limit of {MAX_REPLICATE_PIXELS}",
        )


def check_finite(option: str, value: float, low: float, high: float = math.inf) -> None:
    """A finite float in [low, high]; NaN fails every comparison, so it is tested explicitly."""
    if not (math.isfinite(value) and low <= value <= high):
        raise InputError(None, f"{option} {value} must be finite and in [{low}, {high}]")
