"""A parameterisation of the whole sphere adapted to one lobe, for chi-square histograms.

Mitsuba's ``SphericalDomain`` (cells uniform in cos(theta) and phi about +Z) puts a GGX lobe of
alpha = 1e-4 into one cell. This domain is centred on the lobe's axis (the mirror direction, or
the normal for the diffuse lobe) and stretched so that cells resolve the lobe's width:

    beta = kappa(g) * (exp(lambda(g) * s) - 1),   lambda(g) = log(1 + pi / kappa(g)),
    gamma = atan2(sigma2 sin g, sigma1 cos g),    kappa(g) = |(sigma1 cos g, sigma2 sin g)|,

with (s, g) in [0, 1] x [-pi, pi), beta the angle from the axis and gamma the azimuth about it
from e1. s is logarithmic in beta (equal cells span equal ratios of beta, from the lobe's width
kappa out to pi, so the same grid resolves a near-delta peak and the broad diffuse part), and
the elliptical azimuth follows a lobe of widths sigma1 along e1 and sigma2 across it (a GGX
reflection lobe at grazing incidence is narrower out of the plane of incidence by cos(theta)).
The map is a bijection of the sphere, and dω = sin(beta) kappa lambda e^(lambda s)
sigma1 sigma2 / kappa^2 ds dg, so any pdf can be integrated over its cells.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class LobeDomain:
    axis: np.ndarray  # unit (3,)
    e1: np.ndarray  # unit, orthogonal to axis: the wide direction of the lobe
    sigma1: float  # lobe width along e1 (radians)
    sigma2: float  # lobe width along axis x e1
    n_s: int = 48
    n_g: int = 64

    @property
    def e2(self) -> np.ndarray:
        return np.cross(self.axis, self.e1)

    @property
    def n_cells(self) -> int:
        return self.n_s * self.n_g

    def _kappa_lambda(self, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        kappa = np.hypot(self.sigma1 * np.cos(g), self.sigma2 * np.sin(g))
        return kappa, np.log1p(np.pi / kappa)

    def forward(self, s: np.ndarray, g: np.ndarray,
                jacobian: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """Directions (..., 3) and the solid-angle Jacobian dω / (ds dg)."""
        a, b = self.sigma1 * np.cos(g), self.sigma2 * np.sin(g)
        kappa = np.hypot(a, b)
        lam = np.log1p(np.pi / kappa)
        e = np.exp(lam * s)
        beta = kappa * (e - 1.0)
        beta = np.where(lam * s < 1e-3, kappa * np.expm1(lam * s), beta)  # precision near 0
        sb = np.sin(beta)
        cg, sg = a / kappa, b / kappa  # cos and sin of the azimuth gamma
        d = (np.cos(beta)[..., None] * self.axis + (sb * cg)[..., None] * self.e1
             + (sb * sg)[..., None] * self.e2)
        if not jacobian:
            return d, None
        return d, sb * lam * e * (self.sigma1 * self.sigma2 / kappa)

    def backward(self, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = np.asarray(d, dtype=np.float64)
        c = d @ self.axis
        x = d @ self.e1
        y = d @ self.e2
        beta = np.arctan2(np.hypot(x, y), c)
        g = np.arctan2(self.sigma1 * y, self.sigma2 * x)
        kappa, lam = self._kappa_lambda(g)
        return np.log1p(beta / kappa) / lam, g

    def cell_of(self, d: np.ndarray) -> np.ndarray:
        s, g = self.backward(d)
        i = np.clip(np.floor(s * self.n_s).astype(np.int64), 0, self.n_s - 1)
        j = np.clip(np.floor((g + np.pi) / TWO_PI * self.n_g).astype(np.int64), 0, self.n_g - 1)
        return i * self.n_g + j

    def angle(self, d: np.ndarray) -> np.ndarray:
        """beta: the angle from the axis."""
        d = np.asarray(d, dtype=np.float64)
        return np.arctan2(np.linalg.norm(np.cross(d, self.axis), axis=-1), d @ self.axis)


def _gauss_nodes(k: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(k)
    return 0.5 * (x + 1.0), 0.5 * w  # on [0, 1]


def _straddles(domain: LobeDomain, cut: Callable[[np.ndarray], np.ndarray], s0: np.ndarray,
               g0: np.ndarray, ws: np.ndarray, wg: np.ndarray, m: int = 3) -> np.ndarray:
    """Cells that ``cut`` (signed functions of direction, e.g. z for the horizon: (m,) or
    (k, m) values) changes sign in, probed on an (m+1) x (m+1) lattice of each cell (numpy
    only, no kernel call)."""
    t = np.linspace(0.0, 1.0, m + 1)
    qs = s0[:, None, None] + ws[:, None, None] * t[None, :, None]
    qg = g0[:, None, None] + wg[:, None, None] * t[None, None, :]
    qs, qg = np.broadcast_arrays(qs, qg)
    d, _ = domain.forward(qs.reshape(-1), qg.reshape(-1), jacobian=False)
    c = np.asarray(cut(d)).reshape(-1, len(s0), (m + 1) ** 2)  # one row per cut function
    return np.any((c.min(axis=2) <= 0) & (c.max(axis=2) > 0), axis=0)


def integrate_cells(domain: LobeDomain, func: Callable[[np.ndarray], np.ndarray], order: int = 4,
                    refine: int = 4, levels: int = 3, max_refined: float = 0.5,
                    cut: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
    """(n_cells, c) integrals over each cell of ``func`` (directions (m, 3) -> (m, c) values per
    steradian), by ``order`` x ``order`` Gauss-Legendre per cell. Cells where the first column
    is not smooth (zero at some nodes but not all, or varying more than 4x, or crossed by the
    discontinuity ``cut`` changes sign at) are split into ``refine`` x ``refine`` subcells, up
    to ``levels`` times, for at most ``max_refined`` of the cells per level."""
    ds, dg = 1.0 / domain.n_s, TWO_PI / domain.n_g
    ii, jj = np.divmod(np.arange(domain.n_cells), domain.n_g)
    # Each work item: (cell index, s0, g0, width_s, width_g).
    cells = np.arange(domain.n_cells)
    s0, g0 = ii * ds, -np.pi + jj * dg
    ws, wg = np.full(domain.n_cells, ds), np.full(domain.n_cells, dg)
    total = None
    x, w = _gauss_nodes(order)
    for level in range(levels + 1):
        qs = s0[:, None, None] + ws[:, None, None] * x[None, :, None]
        qg = g0[:, None, None] + wg[:, None, None] * x[None, None, :]
        qs, qg = np.broadcast_arrays(qs, qg)
        dirs, jac = domain.forward(qs.reshape(-1), qg.reshape(-1))
        vals = np.atleast_2d(np.asarray(func(dirs), dtype=np.float64).T).T
        vals = vals.reshape(len(cells), order * order, -1)
        weight = (jac.reshape(len(cells), order * order)
                  * np.outer(w, w).reshape(-1)[None, :] * (ws * wg)[:, None])
        if total is None:
            total = np.zeros((domain.n_cells, vals.shape[-1]))
        contrib = np.einsum("ck,ckv->cv", weight, vals)
        key = vals[..., 0] * jac.reshape(len(cells), order * order)
        lo, hi = key.min(axis=1), key.max(axis=1)
        rough = ((lo <= 0) & (hi > 0)) | (hi > 4.0 * np.maximum(lo, 0))
        straddle = np.zeros(len(cells), dtype=bool)
        if cut is not None:
            straddle = _straddles(domain, cut, s0, g0, ws, wg)
            rough |= straddle
        if level == levels or not rough.any():
            np.add.at(total, cells, contrib)
            break
        # Refine the roughest cells (cut ones first, then by their share of the mass).
        score = np.where(rough, contrib[:, 0] + straddle + 1e-300, -1.0)
        limit = max(1, int(max_refined * domain.n_cells))
        pick = np.zeros(len(cells), dtype=bool)
        pick[np.argsort(-score)[:limit]] = True
        pick &= rough
        np.add.at(total, cells[~pick], contrib[~pick])
        sub = np.arange(refine)
        si, gi = np.meshgrid(sub, sub, indexing="ij")
        si, gi = si.reshape(-1), gi.reshape(-1)
        cells = np.repeat(cells[pick], refine * refine)
        nws, nwg = np.repeat(ws[pick] / refine, refine * refine), np.repeat(wg[pick] / refine,
                                                                          refine * refine)
        s0 = np.repeat(s0[pick], refine * refine) + np.tile(si, pick.sum()) * nws
        g0 = np.repeat(g0[pick], refine * refine) + np.tile(gi, pick.sum()) * nwg
        ws, wg = nws, nwg
    return total


# ---- histogram bins: what a sample is counted in, and the pdf integrated over exactly that ----
Func = Callable[[np.ndarray], np.ndarray]


def _horizon(d: np.ndarray) -> np.ndarray:
    return d[:, 2]


@dataclass(frozen=True)
class CellBins:
    """One bin per cell of ``domain``; rejected samples get their own bin."""

    domain: LobeDomain
    includes_rejected = False

    @property
    def n_bins(self) -> int:
        return self.domain.n_cells

    @property
    def shape(self) -> tuple[int, int]:
        return (self.domain.n_s, self.domain.n_g)

    def bin_of(self, d: np.ndarray) -> np.ndarray:
        return self.domain.cell_of(d)

    def integrate(self, func: Func, order: int) -> tuple[np.ndarray, np.ndarray]:
        """(per bin (n_bins, c), over the sphere (c,)) integrals of ``func``."""
        cells = integrate_cells(self.domain, func, order=order, cut=_horizon)
        return cells, cells.sum(axis=0)


@dataclass(frozen=True)
class CoreBins:
    """A lobe too narrow to bin finely: two bins, the disk beta < radius about the axis
    (integrated on ``domain``, which resolves the lobe, with the disk's edge refined as a cut)
    and everything else, rejected samples included. The second bin's expected count is the
    complement of the first, so the test does not lean on the quadrature of the whole pdf
    (which float32 noise in the pdf limits to about 2e-4 for these lobes; it is still returned,
    for the normalisation check)."""

    domain: LobeDomain
    radius: float
    includes_rejected = True

    @property
    def n_bins(self) -> int:
        return 1

    @property
    def shape(self) -> tuple[int, int]:
        return (1, 1)

    def bin_of(self, d: np.ndarray) -> np.ndarray:
        return np.where(self.domain.angle(d) < self.radius, 0, -1)

    def integrate(self, func: Func, order: int) -> tuple[np.ndarray, np.ndarray]:
        """(the disk (1, c), the sphere (c,)) integrals of ``func``."""

        def edge(d: np.ndarray) -> np.ndarray:
            return np.stack([d[:, 2], self.domain.angle(d) - self.radius])

        def inside(d: np.ndarray) -> np.ndarray:
            v = np.atleast_2d(np.asarray(func(d), dtype=np.float64).T).T
            return v * (self.domain.angle(d) < self.radius)[:, None]

        core = integrate_cells(self.domain, inside, order=order, cut=edge).sum(axis=0)
        total = integrate_cells(self.domain, func, order=order, cut=_horizon).sum(axis=0)
        return core[None, :], total
