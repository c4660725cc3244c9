"""The BRDF sampling chi-square grid, shared by ``vpt chi2`` and the pytest suite.

Grid: roughness {1e-3, 0.01, 0.05, 0.2, 0.5, 1} x incident theta {0, 30, 60, 85,
89.5} deg x materials, per lobe:

- ``diffuse``: the cosine lobe depends on none of these but the incidence (wo.z > 0), so only
  theta varies (5 points);
- ``specular``: VNDF sampling depends on alpha and wo only (30 points);
- ``combined``: the multi-lobe sampler, whose lobe choice p_spec depends on the material too
  (150 points). Materials: white, orange and black dielectrics, an out-of-range "hot" base
  colour, and a white metal. p_spec = clamp(Fs / (Fs + lum(c_diff)(1 - Fs)), 0.01, 0.99) with
  Fs >= f0 >= 0.04 and lum(c_diff) <= 1 for glTF inputs, so the lower clamp needs
  Fs / (Fs + 1 - Fs) < 0.01, i.e. Fs < 0.01: no valid glTF material reaches it (white
  dielectrics bottom out at p_spec = 0.04 at normal incidence). Black dielectrics and every
  metal have no diffuse term (c_diff = 0) and sample the specular lobe alone (p_spec = 1); the
  upper clamp 0.99 is reached by dielectrics whose Fresnel dominates. The lower clamp is
  exercised with base colour (25, 10, 2), outside glTF's [0, 1] but a legal input of
  brdf_params. Metals of other colours have the same sampler (p_spec = 1 whatever the colour),
  so one metal suffices here; the albedo tests use more colours.

Domain and bins (oracle/shader_checks/lobe_domain.py). Mitsuba's SphericalDomain would put a lobe
of alpha = 1e-4 into one cell, so each point gets a :class:`LobeDomain` centred on its lobe's
axis (the normal for "diffuse", the mirror direction otherwise), logarithmic in the angle from
it and elliptical in azimuth, with widths sigma1 = 2 alpha in the plane of incidence and
sigma2 = sigma1 max(cos(theta), 0.01, sigma1) across it (narrow lobes are cos(theta) narrower
across at grazing incidence): 40 x 64 cells, plus an explicit cell for rejected samples whose
expected count is N (1 - integral of the pdf). Expected counts: 4 x 4 Gauss-Legendre per cell,
refined 4 x 4 up to three times where the pdf is cut (the horizon) or varies more than 4x.

Near-delta lobes. Roughness 1e-3 and 0.01 both give alpha = 1e-4 (clamped / exact). Up to
85 deg they are tested like the others, resolved by the cells. At 89.5 deg float32 itself
cannot resolve them: wi.x is near -1 there, spaced 6e-8, i.e. 6.9e-6 rad in the plane of
incidence against a lobe 2e-4 wide, so sampled directions sit on a lattice that aliases any
fine histogram, and specular_pdf (which rebuilds h from wo + wi, cancelling in x) carries
several % float32 noise, so its integral is only good to ~2e-4. Those 12 points get the coarse
check (CoreBins): the fraction of samples within 100 lattice steps (6.9e-4 rad) of the mirror
direction against the pdf's mass there, integrated on the fine domain; their shape is left to
the pointwise checks, which hold at every point.

One family-wise level for the whole grid (``LEVELS["chi2_grid"]``, oracle/stats/levels.py),
Šidák-corrected over its 185 points.
"""

from __future__ import annotations

import time
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from oracle.shader_checks.lobe_domain import CellBins, CoreBins, LobeDomain
from oracle.stats.chi2 import Chi2Result, dump_tables, pearson
from oracle.stats.corrections import sidak
from oracle.stats.levels import LEVELS
from vulkan_pt.harness.kernels import BrdfKernels, BrdfMaterial

ROUGHNESS = (1e-3, 0.01, 0.05, 0.2, 0.5, 1.0)
THETA_DEG = (0.0, 30.0, 60.0, 85.0, 89.5)
COLOURS = {
    "white": (1.0, 1.0, 1.0),
    "orange": (1.0, 0.5, 0.1),
    "black": (0.0, 0.0, 0.0),
    "hot": (25.0, 10.0, 2.0),  # outside glTF's range: reaches p_spec's lower clamp
}
# (metallic, colour) of the combined-lobe points.
CHI2_MATERIALS = ((0.0, "white"), (0.0, "orange"), (0.0, "black"), (0.0, "hot"), (1.0, "white"))
ANISOTROPY_FLOOR = 0.01
# float32 spacing of wi.x near -1: an angle of WI_ULP / cos(theta) in the plane of incidence.
# Histogram cells must be RESOLUTION_MARGIN times coarser (see the module docstring).
WI_ULP = 6e-8
# Quadrature of the pdf over the sphere is good to ~1e-4 (2e-4 where float32 noise in
# specular_pdf dominates, alpha = 1e-4 at 89.5 deg); more than this above 1 is a failure.
INTEGRAL_TOLERANCE = 1e-3
RESOLUTION_MARGIN = 100.0


@dataclass(frozen=True)
class GridPoint:
    lobe: str  # diffuse | specular | combined
    theta_deg: float
    roughness: float | None = None  # None: the lobe does not depend on it
    metallic: float | None = None
    colour: str | None = None

    @property
    def key(self) -> str:
        parts = [self.lobe, f"theta={self.theta_deg:g}"]
        if self.roughness is not None:
            parts.append(f"r={self.roughness:g}")
        if self.metallic is not None:
            parts.append(f"m={self.metallic:g}")
        if self.colour is not None:
            parts.append(self.colour)
        return ",".join(parts)

    @property
    def seed(self) -> int:
        return zlib.crc32(self.key.encode())

    def material(self) -> BrdfMaterial:
        return BrdfMaterial(COLOURS[self.colour or "white"], self.metallic or 0.0,
                            1.0 if self.roughness is None else self.roughness)

    def wo(self) -> np.ndarray:
        t = np.radians(self.theta_deg)
        return np.array([np.sin(t), 0.0, np.cos(t)], dtype=np.float32)


def full_grid() -> list[GridPoint]:
    pts = [GridPoint("diffuse", t) for t in THETA_DEG]
    pts += [GridPoint("specular", t, r) for r in ROUGHNESS for t in THETA_DEG]
    pts += [GridPoint("combined", t, r, m, c) for r in ROUGHNESS for t in THETA_DEG
            for m, c in CHI2_MATERIALS]
    return pts


def select(points: list[GridPoint], lobe: str | None = None, roughness: float | None = None,
           theta: float | None = None, metallic: float | None = None,
           colour: str | None = None) -> list[GridPoint]:
    """Filter; a filter on a parameter a lobe does not depend on keeps the point."""

    def ok(value: float | None, want: float | None) -> bool:
        return want is None or value is None or abs(value - want) <= 1e-9 * max(1.0, abs(want))

    return [p for p in points if (lobe is None or p.lobe == lobe) and ok(p.roughness, roughness)
            and ok(p.theta_deg, theta) and ok(p.metallic, metallic)
            and (colour is None or p.colour is None or p.colour == colour)]


@dataclass(frozen=True)
class GridConfig:
    samples: int = 400_000
    n_s: int = 40
    n_g: int = 64
    order: int = 4
    alpha: float = LEVELS["chi2_grid"].alpha
    n_tests: int | None = None  # Šidák family size; None: the number of points run
    dump_dir: Path | None = None  # failing points' tables go here
    keep_tables: frozenset[str] = frozenset()  # keys of points whose tables are kept anyway


@dataclass
class PointResult:
    point: GridPoint
    statistic: float
    dof: int
    p_value: float
    level: float  # the per-test significance level after the Šidák correction
    passed: bool
    integral: float  # quadrature of the lobe pdf over the sphere
    rejected: float  # fraction of samples the sampler rejected
    albedo: list[float] | None  # combined points: quadrature of f cos over the sphere (rgb)
    seconds: float
    albedo_mc: list[float] | None = None  # combined points: the sampler's mean weight (rgb)
    albedo_mc_se: list[float] | None = None  # and its standard error
    dump: str | None = None
    notes: list[str] = field(default_factory=list)

    def record(self) -> dict:
        """JSON-ready: the point's parameters, statistic, p_value, passed and the rest."""
        d = asdict(self)
        d["point"] = asdict(self.point)
        d["key"] = self.point.key
        return {k: (None if isinstance(v, float) and not np.isfinite(v) else v)
                for k, v in d.items()}


def bins_for(point: GridPoint, config: GridConfig) -> CellBins | CoreBins:
    wo = point.wo().astype(np.float64)
    if point.lobe == "diffuse":
        return CellBins(LobeDomain(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), 1.0,
                                   1.0, config.n_s, config.n_g))
    alpha = float(np.clip(np.float32(point.roughness) ** 2, 1e-4, 1.0))
    r = np.array([-wo[0], -wo[1], wo[2]])
    r /= np.linalg.norm(r)
    e1 = np.array([wo[2], 0.0, wo[0]])  # in the plane of incidence, orthogonal to r
    e1 -= r * (e1 @ r)
    e1 /= np.linalg.norm(e1)
    sigma1 = min(2.0 * alpha, 1.0)
    # Narrow lobes are cos(theta) narrower across the plane of incidence; broad ones are not.
    sigma2 = sigma1 * max(float(wo[2]), ANISOTROPY_FLOOR, sigma1)
    fine = LobeDomain(r, e1, sigma1, sigma2, config.n_s, config.n_g)
    floor = RESOLUTION_MARGIN * WI_ULP / max(float(wo[2]), 1e-6)
    if sigma1 >= floor:
        return CellBins(fine)
    # Below what float32 wi resolves: the disk of radius `floor` about the mirror direction,
    # where the lobe's mass must land, against everything else (CoreBins).
    return CoreBins(fine, floor)


def sample_point(kernels: BrdfKernels, point: GridPoint, n: int):
    rng = np.random.default_rng(point.seed)
    u = rng.random((n, 3), dtype=np.float32)  # multiples of 2^-24 in [0, 1), as the sampler
    return kernels.sample(point.material(), point.wo(), u[:, 0], u[:, 1:], lobe=point.lobe)


def lobe_integrals(kernels: BrdfKernels, point: GridPoint, bins: CellBins | CoreBins,
                   order: int) -> tuple[np.ndarray, np.ndarray]:
    """Integrals of the lobe's pdf and of f cos (rgb; meaningful for "combined"): per bin
    (n_bins, 4) and over the sphere (4,)."""
    material, wo = point.material(), point.wo()

    def func(dirs: np.ndarray) -> np.ndarray:
        e = kernels.eval(material, wo, dirs.astype(np.float32))
        pdf = {"combined": e.pdf, "specular": e.pdf_specular, "diffuse": e.pdf_diffuse}[point.lobe]
        cos = np.maximum(dirs[:, 2], 0.0)
        return np.column_stack([pdf, e.f * cos[:, None]])

    return bins.integrate(func, order)


def run_point(kernels: BrdfKernels, point: GridPoint, config: GridConfig,
              level: float) -> PointResult:
    t0 = time.perf_counter()
    bins = bins_for(point, config)
    s = sample_point(kernels, point, config.samples)
    integrals, total = lobe_integrals(kernels, point, bins, config.order)
    n = config.samples
    b = bins.bin_of(s.wi[s.valid])
    hist = np.bincount(b[b >= 0], minlength=bins.n_bins).astype(np.float64)
    # The last bin: rejected samples (CoreBins: and every sample outside its disk).
    observed = np.append(hist, n - hist.sum())
    expected = np.append(n * integrals[:, 0], n * max(0.0, 1.0 - integrals[:, 0].sum()))
    res: Chi2Result = pearson(observed, expected)
    integral = float(total[0])
    notes = []
    passed = res.passed(level)
    if integral > 1.0 + INTEGRAL_TOLERANCE:
        notes.append(f"pdf integrates to {integral:.6f} > 1")
        passed = False
    if res.zero_expected_hits:  # quadrature slivers at the horizon; pooled, not fatal
        notes.append(f"{res.zero_expected_hits} samples in cells of expected count 0")
    albedo = total[1:4].tolist() if point.lobe == "combined" else None
    out = PointResult(point, res.statistic, res.dof, res.p_value, level, passed, integral,
                      float((~s.valid).mean()), albedo, time.perf_counter() - t0, notes=notes)
    if point.lobe == "combined":  # rejected samples carry weight 0, as in the path tracer
        w = s.weight.astype(np.float64)
        out.albedo_mc = w.mean(axis=0).tolist()
        out.albedo_mc_se = (w.std(axis=0) / np.sqrt(n)).tolist()
    if (not passed or point.key in config.keep_tables) and config.dump_dir is not None:
        safe = point.key.replace(",", "_").replace("=", "")
        path = dump_tables(
            Path(config.dump_dir) / f"chi2_{safe}.txt", hist.reshape(bins.shape),
            expected[:-1].reshape(bins.shape),
            header=(f"{point.key}: rows s (log angle from the lobe axis), columns azimuth; "
                    f"statistic {res.statistic:.1f}, dof {res.dof}, p {res.p_value:.3g} "
                    f"{'>' if passed else '<='} {level:.3g}; {'; '.join(notes)}"),
            extra={"last_bin_observed": observed[-1], "last_bin_expected": expected[-1],
                   "integral": integral},
        )
        out.dump = str(path)
    return out


def run_grid(kernels: BrdfKernels, points: list[GridPoint], config: GridConfig,
             stop_on_failure: bool = False, progress=None) -> list[PointResult]:
    """Runs ``points`` at the Šidák level of ``config.n_tests`` (default: len(points))."""
    level = sidak(config.alpha, config.n_tests or len(points))
    results = []
    for p in points:
        r = run_point(kernels, p, config, level)
        results.append(r)
        if progress is not None:
            progress(r)
        if stop_on_failure and not r.passed:
            break
    return results
