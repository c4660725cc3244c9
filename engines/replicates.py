"""Independent replicates, the unit of independence of every image-level test: their seeds, their
moments and the one result type every engine returns (the seam's currency).

Variance comes from replicates only, never from the correlated QMC samples inside one render. A
replicate with a NaN / Inf or a negative channel is counted per replicate and reported; nothing
is dropped or clamped (a NaN in a replicate makes that pixel's mean NaN, which the tests see).
This module imports nothing of the project: every engine and the verdict layer use it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

# Replicate k of a request with master seed s renders with seed (s * stride + k) mod 2^32; each
# renderer has its own stride (its seeds mean different things: a Sobol scramble and frame key
# on the Vulkan side, Mitsuba's sampler seed on the other).
SEED_STRIDES = {"vulkan": 7919, "mitsuba": 1_000_003}


def replicate_seed(master: int, k: int, renderer: str) -> int:
    return (master * SEED_STRIDES[renderer] + k) % (1 << 32)


def replicate_seeds(master: int, count: int, renderer: str) -> list[int]:
    return [replicate_seed(master, k, renderer) for k in range(count)]


def replicate_moments(images: Sequence[np.ndarray] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mean, variance of the mean) of K replicate images stacked on axis 0: the unbiased
    sample variance of the replicates divided by K. NaN pixels stay NaN (callers count them)."""
    stack = np.asarray(images, dtype=np.float64)
    k = stack.shape[0]
    if k < 2:
        raise ValueError("a variance needs at least 2 replicates")
    with np.errstate(invalid="ignore"):
        return stack.mean(axis=0), stack.var(axis=0, ddof=1) / k


def invalid_pixel_counts(image: np.ndarray) -> tuple[int, int]:
    """(pixels with a NaN or Inf channel, pixels with a negative channel) of one (H, W, C) image."""
    with np.errstate(invalid="ignore"):
        return (
            int(np.count_nonzero(~np.isfinite(image).all(axis=-1))),
            int(np.count_nonzero((image < 0).any(axis=-1))),
        )


@dataclass(frozen=True)
class InvalidSamples:
    """Samples a renderer's shader counted as NaN, Inf or negative. They contribute zero to the
    image and are reported, never dropped."""

    nan: int = 0
    inf: int = 0
    negative: int = 0

    def __add__(self, other: InvalidSamples) -> InvalidSamples:
        return InvalidSamples(self.nan + other.nan, self.inf + other.inf,
                              self.negative + other.negative)

    @property
    def total(self) -> int:
        return self.nan + self.inf + self.negative

    def as_dict(self) -> dict[str, int]:
        return {"nan": self.nan, "inf": self.inf, "negative": self.negative}


@dataclass
class ReplicateResult:
    """K independent replicates of one render, from either renderer."""

    renderer: str  # "vulkan" or "mitsuba"
    mean: np.ndarray  # (H, W, 3) float64
    variance_of_mean: np.ndarray  # (H, W, 3) float64: sample variance of the replicates / K
    spp: int  # per replicate
    seeds: list[int]
    seconds: list[float]  # wall time of each replicate's sampling (as rendered, not as loaded)
    nonfinite_pixels: list[int]  # per replicate: pixels with a NaN or Inf channel
    negative_pixels: list[int]  # per replicate: pixels with a negative channel
    images: np.ndarray | None = None  # (K, H, W, 3) float32 replicate images, when kept
    info: dict[str, Any] = field(default_factory=dict)  # renderer-specific, JSON-ready
    # Summed over the replicates; None where the renderer does not count samples (Mitsuba).
    invalid_samples: InvalidSamples | None = None

    def __post_init__(self) -> None:
        if isinstance(self.invalid_samples, dict):  # read back from a summary's JSON
            self.invalid_samples = InvalidSamples(**self.invalid_samples)

    @property
    def replicates(self) -> int:
        return len(self.seeds)

    @classmethod
    def from_images(
        cls,
        renderer: str,
        images: Sequence[np.ndarray],
        seeds: list[int],
        spp: int,
        seconds: list[float],
        info: dict[str, Any] | None = None,
        keep_images: bool = True,
        invalid_samples: InvalidSamples | None = None,
    ) -> ReplicateResult:
        stack = np.stack([np.asarray(i, dtype=np.float64) for i in images])
        mean, variance_of_mean = replicate_moments(stack)
        counts = [invalid_pixel_counts(i) for i in stack]
        return cls(
            renderer=renderer,
            mean=mean,
            variance_of_mean=variance_of_mean,
            spp=spp,
            seeds=list(seeds),
            seconds=list(seconds),
            nonfinite_pixels=[c[0] for c in counts],
            negative_pixels=[c[1] for c in counts],
            images=stack.astype(np.float32) if keep_images else None,
            info=dict(info or {}),
            invalid_samples=invalid_samples,
        )

    def summary(self) -> dict[str, Any]:
        """Everything but the images, JSON-ready."""
        d = asdict(self)
        for key in ("mean", "variance_of_mean", "images"):
            d.pop(key)
        d["replicates"] = self.replicates
        return d
