"""The image-level verdict: do two renderers' replicate images have the same expectation?

Three levels, each a Welch test of a per-replicate statistic (oracle.stats.welch), per channel:
- image: each replicate's weighted image sum, weights ``w = mean / variance`` per pixel from an
  independent pilot (optimal for a uniform relative bias, image x (1 + d); any weights fixed
  before the test keep it valid, so the pilot must not share replicates with a or b) — sees a
  small bias spread over the whole image; without a pilot, the plain image mean;
- tile: each replicate's mean over every ``TILE`` x ``TILE`` tile — sees a local bias;
- pixel: every pixel — sees a bias confined to a few pixels.
Within a level, the p-values are combined into one family p-value: Šidák over the channels
(image), Šidák over tiles x channels (tile), Benjamini–Hochberg over pixels x channels (pixel:
min q is the family p-value when no pixel is biased, and BH keeps power when many are). The
scene's p-value is Šidák over the three levels, so the scene's family-wise level is the
``alpha`` it states. A NaN or Inf in any replicate fails the scene outright.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from oracle.stats.corrections import benjamini_hochberg, sidak, sidak_combine
from oracle.stats.welch import WelchResult, tile_means, welch

TILE = 16
LEVELS = ("image", "tile", "pixel")
LUMINANCE = np.array([0.212671, 0.715160, 0.072169])
CI_LEVEL = 0.95  # of the reported bias interval (a description, not the test)


@dataclass
class LevelResult:
    level: str
    p_value: float  # the level's family p-value
    tests: int  # statistics x channels tested
    worst: dict[str, Any]  # where the smallest p-value is
    rel_mdb: float  # smallest relative bias this level could detect (see ImageVerdict)
    per_test_level: float


@dataclass
class ImageVerdict:
    passed: bool
    p_value: float  # Šidák over the levels
    alpha: float
    levels: list[LevelResult]
    rel_bias: float  # (S_a - S_b) / S_b, S the image-level statistic of the luminance
    rel_bias_ci: tuple[float, float]
    rel_mdb_image: float  # smallest uniform relative bias (image x (1 + d)) detectable
    rel_se: dict[str, float]  # each side's standard error of the image statistic, relative
    rel_mdb_tile_median: float  # median over lit tiles of the smallest detectable tile bias
    rel_mdb_tile_p90: float
    nonfinite: dict[str, int]  # replicate pixels with a NaN / Inf channel, per side
    negative: dict[str, int]
    image_p: np.ndarray = field(repr=False)  # (C,) raw per-channel p of the image level
    pixel_t: np.ndarray = field(repr=False)  # (H, W, C) Welch t per pixel
    pixel_p: np.ndarray = field(repr=False)  # (H, W, C) Welch p per pixel
    pixel_noisy: np.ndarray = field(repr=False)  # (H, W, C) bool: the pixel has replicate noise
    pixel_q: np.ndarray = field(repr=False)  # (H, W, C) BH q-value per pixel
    tile_p: np.ndarray = field(repr=False)  # (TH, TW, C)
    tile_noisy: np.ndarray = field(repr=False)
    tile_rel_mdb: np.ndarray = field(repr=False)  # (TH, TW) smallest detectable tile bias

    def level(self, name: str) -> LevelResult:
        return next(lv for lv in self.levels if lv.level == name)

    def to_json(self) -> dict[str, Any]:
        return {
            "passed": self.passed,
            "p_value": self.p_value,
            "alpha": self.alpha,
            "rel_bias": self.rel_bias,
            "rel_bias_ci": list(self.rel_bias_ci),
            "rel_bias_ci_level": CI_LEVEL,
            "rel_mdb_image": self.rel_mdb_image,
            "rel_se": self.rel_se,
            "rel_mdb_tile_median": self.rel_mdb_tile_median,
            "rel_mdb_tile_p90": self.rel_mdb_tile_p90,
            "nonfinite": self.nonfinite,
            "negative": self.negative,
            "levels": [lv.__dict__ for lv in self.levels],
        }

    def summary(self) -> str:
        lv = ", ".join(f"{x.level} p={x.p_value:.3g}" for x in self.levels)
        return (
            f"{'PASS' if self.passed else 'FAIL'} p={self.p_value:.3g} (alpha {self.alpha:g}; "
            f"{lv}); bias {100 * self.rel_bias:+.3f} % "
            f"[{100 * self.rel_bias_ci[0]:+.3f}, {100 * self.rel_bias_ci[1]:+.3f}]; "
            f"detectable: image {100 * self.rel_mdb_image:.2f} %, 16x16 tile "
            f"{100 * self.rel_mdb_tile_median:.1f} % (median)"
        )


def _worst(res: WelchResult, unravel: tuple[int, ...]) -> dict[str, Any]:
    p = np.where(np.isfinite(res.p), res.p, 1.0)
    i = int(np.argmin(p))
    where = [int(x) for x in np.unravel_index(i, unravel)]
    return {
        "index": where,
        "p": float(p.reshape(-1)[i]),
        "t": float(res.t.reshape(-1)[i]),
        "diff": float(res.diff.reshape(-1)[i]),
        "reference": float(res.mean_b.reshape(-1)[i]),
    }


def _min_finite(x: np.ndarray) -> float:
    x = np.asarray(x, dtype=np.float64)
    x = x[np.isfinite(x)]
    return float(x.min()) if x.size else float("inf")


def _median_finite(x: np.ndarray) -> float:
    x = np.asarray(x, dtype=np.float64)
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else float("inf")


def _invalid_counts(images: np.ndarray) -> tuple[int, int]:
    with np.errstate(invalid="ignore"):
        return (int((~np.isfinite(images)).any(axis=-1).sum()), int((images < 0).any(-1).sum()))


WEIGHT_CAP = 20.0  # x the median weight: a pixel whose pilot missed its tail cannot dominate
SMOOTH_RADIUS = 2


def _box(x: np.ndarray, r: int) -> np.ndarray:
    """Mean over a (2r+1)^2 window, clamped at the borders. Summed directly over the window, not
    by a summed-area table: variances span many decades within one image (a sun beside a
    shadow), and differences of large cumulative sums cancel the small ones to 0 or below."""
    n = 2 * r + 1
    windows = np.lib.stride_tricks.sliding_window_view(np.pad(x, r, mode="edge"), (n, n))
    return windows.mean(axis=(-2, -1))


def pilot_weights(mean: np.ndarray, variance: np.ndarray) -> np.ndarray:
    """(H, W, C) weights ``|mean| / variance`` (the optimal weights for a uniform relative bias)
    from an independent pilot's estimate of the reference mean and of the variance of the
    test's difference (both sides), capped at WEIGHT_CAP x their median. Pixels the pilot saw
    as noiseless (a directly seen env) get weight 0: the pixel level tests them to float
    precision, and with any weight they would make the image level's detectable bias that of a
    trivial global scale. Without any noisy pixel, uniform weights."""
    mean = np.abs(np.asarray(mean, dtype=np.float64))
    var = np.asarray(variance, dtype=np.float64)
    noisy = (var > 0) & (mean > 0) & np.isfinite(var)
    # A pilot variance has few degrees of freedom: pooled over a 5x5 window and the channels it
    # is stable enough to weight by (a chance near-zero estimate would otherwise take the cap).
    var = np.where(noisy, var, 0.0)
    pooled = _box(var.mean(axis=-1), SMOOTH_RADIUS) / np.maximum(
        _box(noisy.any(axis=-1).astype(np.float64), SMOOTH_RADIUS), 1e-12)
    var = np.broadcast_to(pooled[..., None], var.shape)
    if not noisy.any():
        return np.ones(mean.shape)
    w = np.zeros(mean.shape)
    w[noisy] = mean[noisy] / var[noisy]
    return np.minimum(w, WEIGHT_CAP * float(np.median(w[noisy])))


def compare_images(a: np.ndarray, b: np.ndarray, alpha: float,
                   weights: np.ndarray | None = None) -> ImageVerdict:
    """a: (Ka, H, W, C) replicates of the renderer under test, b: (Kb, H, W, C) of the
    reference (or another run of the same renderer, A/A); ``weights`` (H, W, C) from
    :func:`pilot_weights` of an independent pilot, or None for the plain image mean."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape[1:] != b.shape[1:]:
        raise ValueError(f"replicate shapes differ: {a.shape[1:]} vs {b.shape[1:]}")
    bad_a, neg_a = _invalid_counts(a)
    bad_b, neg_b = _invalid_counts(b)
    nonfinite = {"a": bad_a, "b": bad_b}
    negative = {"a": neg_a, "b": neg_b}
    a_f = np.where(np.isfinite(a), a, 0.0)  # tested only when nothing is non-finite
    b_f = np.where(np.isfinite(b), b, 0.0)
    channels = a.shape[-1]
    level_alpha = sidak(alpha, len(LEVELS))

    w = np.ones(a.shape[1:]) if weights is None else np.asarray(weights, dtype=np.float64)
    if not w.any():  # nothing to weight (no surface in view): the plain image mean
        w = np.ones(a.shape[1:])
    wsum = np.maximum(w.sum(axis=(0, 1)), 1e-300)
    image = welch((a_f * w).sum(axis=(1, 2)) / wsum, (b_f * w).sum(axis=(1, 2)) / wsum)  # (C,)
    image_level = sidak(level_alpha, channels)
    tiles = welch(tile_means(a_f, TILE), tile_means(b_f, TILE))  # (TH, TW, C)
    tile_level = sidak(level_alpha, tiles.p.size)
    pixels = welch(a_f, b_f)  # (H, W, C)
    q = benjamini_hochberg(np.where(np.isfinite(pixels.p), pixels.p, 1.0))
    pixel_level = sidak(level_alpha, pixels.p.size)  # for the detectable-bias figure only

    tile_rel = np.fmin.reduce(tiles.rel_mdb(tile_level), axis=-1)  # a black channel is NaN
    lit = tiles.mean_b.mean(axis=-1) > 0.01 * float(b_f.mean())
    tile_mdb = tile_rel[lit & np.isfinite(tile_rel)]
    if not tile_mdb.size:
        tile_mdb = np.array([np.inf])
    levels = [
        LevelResult("image", sidak_combine(image.p), channels, _worst(image, image.p.shape),
                    _min_finite(image.rel_mdb(image_level)), image_level),
        LevelResult("tile", sidak_combine(tiles.p.reshape(-1)), int(tiles.p.size),
                    _worst(tiles, tiles.p.shape), _median_finite(tile_mdb), tile_level),
        LevelResult("pixel", float(q.min()) if q.size else 1.0, int(q.size),
                    _worst(pixels, pixels.p.shape),
                    _median_finite(np.min(pixels.rel_mdb(pixel_level), axis=-1)),
                    pixel_level),
    ]
    p_scene = sidak_combine([lv.p_value for lv in levels])

    lum_w = LUMINANCE[:channels] / wsum
    lum_a, lum_b = (a_f * w).sum(axis=(1, 2)) @ lum_w, (b_f * w).sum(axis=(1, 2)) @ lum_w
    lum = welch(lum_a, lum_b)
    ref = float(lum.mean_b)
    half = float(lum.mdb(1.0 - CI_LEVEL))
    scale = abs(ref) if ref != 0 else 1.0
    passed = p_scene > alpha and bad_a == 0 and bad_b == 0
    return ImageVerdict(
        passed=passed,
        p_value=p_scene,
        alpha=alpha,
        levels=levels,
        rel_bias=float(lum.diff) / scale,
        rel_bias_ci=((float(lum.diff) - half) / scale, (float(lum.diff) + half) / scale),
        rel_mdb_image=levels[0].rel_mdb,
        rel_se={side: float(np.sqrt(x.var(ddof=1) / len(x))) / scale
                for side, x in (("a", lum_a), ("b", lum_b))},
        rel_mdb_tile_median=levels[1].rel_mdb,
        rel_mdb_tile_p90=float(np.percentile(tile_mdb, 90)),
        nonfinite=nonfinite,
        negative=negative,
        image_p=image.p,
        pixel_t=pixels.t,
        pixel_p=pixels.p,
        pixel_noisy=pixels.noisy,
        pixel_q=q,
        tile_p=tiles.p,
        tile_noisy=tiles.noisy,
        tile_rel_mdb=tile_rel,
    )
