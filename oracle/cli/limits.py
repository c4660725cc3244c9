"""The bounds of the CLI's own numeric options, and the checks that name the option that broke
one. The render settings' bounds (image size, spp, bounces, seed) and ``check_int`` live in
``scenes.settings``, where ``RenderSettings.validate`` enforces them for the Python API too.

Sizes are bounded by memory, not by patience: replicates decide how much both renderers hold at
once, so their bound is tight.
"""

from __future__ import annotations

import math

from scenes.errors import InputError
from scenes.settings import check_int as check_int  # the commands' one range check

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
