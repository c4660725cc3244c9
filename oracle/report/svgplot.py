"""Line plots as inline SVG, written by hand: log or linear axes, error bars, guide lines of a
given log-log slope, horizontal bands (the bias floor with its interval) and a legend."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

from oracle.report.html import esc

_IDS = itertools.count()  # unique clip-path ids within a page, deterministic
PALETTE = {"vulkan": "#1f5fbf", "vulkan_denoised": "#14a38b", "mitsuba": "#d9480f",
           "vulkan_pcg": "#8e44ad", "guide": "#888888"}


@dataclass
class Series:
    label: str
    x: list[float]
    y: list[float]
    err: list[float] | None = None  # symmetric error bar (same units as y)
    color: str = "#1f5fbf"
    dashed: bool = False


@dataclass
class Band:
    """y0..y1 across the whole plot (y0 may be None: from the bottom of the axis)."""

    y0: float | None
    y1: float
    color: str
    label: str


@dataclass
class Guide:
    """A line of log-log ``slope`` through (x0, y0)."""

    slope: float
    x0: float
    y0: float
    label: str


@dataclass
class Plot:
    xlabel: str
    ylabel: str
    title: str = ""
    xlog: bool = True
    ylog: bool = True
    series: list[Series] = field(default_factory=list)
    bands: list[Band] = field(default_factory=list)
    guides: list[Guide] = field(default_factory=list)
    hline: float | None = None  # e.g. y = 0 on a linear axis
    width: int = 500
    height: int = 330


def _ok(v: float | None, log: bool) -> bool:
    return v is not None and math.isfinite(v) and (v > 0 or not log)


def _nice_ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    span = hi - lo or abs(hi) or 1.0
    step = 10 ** math.floor(math.log10(span / n))
    for m in (1, 2, 5, 10):
        if span / (m * step) <= n:
            step *= m
            break
    start = math.ceil(lo / step) * step
    return [start + i * step for i in range(int((hi - start) / step + 1e-9) + 1)]


def _log_ticks(lo: float, hi: float) -> list[float]:
    a, b = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    ticks = [10.0 ** e for e in range(a, b + 1) if lo <= 10.0 ** e <= hi]
    if len(ticks) < 3:  # less than two decades: 2 and 5 too
        ticks = sorted(m * 10.0 ** e for e in range(a, b + 1) for m in (1, 2, 5)
                       if lo <= m * 10.0 ** e <= hi)
    return ticks


def _label(v: float) -> str:
    if v == 0:
        return "0"
    if abs(v) >= 1e4 or abs(v) < 1e-3:
        return f"{v:.0e}".replace("e-0", "e-").replace("e+0", "e")
    return f"{v:g}"


class _Axis:
    def __init__(self, values: list[float], log: bool, a: float, b: float) -> None:
        self.log = log
        lo, hi = min(values), max(values)
        if log:
            lo, hi = math.log10(lo), math.log10(hi)
        pad = 0.06 * (hi - lo) if hi > lo else 0.5
        self.lo, self.hi, self.a, self.b = lo - pad, hi + pad, a, b

    def __call__(self, v: float) -> float:
        t = math.log10(v) if self.log else v
        return self.a + (t - self.lo) / (self.hi - self.lo) * (self.b - self.a)

    def ticks(self) -> list[float]:
        if self.log:
            return _log_ticks(10 ** self.lo, 10 ** self.hi)
        return _nice_ticks(self.lo, self.hi)

    def inside(self, v: float) -> bool:
        t = math.log10(v) if self.log else v
        return self.lo <= t <= self.hi


def render(p: Plot) -> str:
    left, right, top, bottom = 62, 12, 26 if p.title else 10, 44
    legend_h = 16 * (len(p.series) + len(p.bands) + len(p.guides))
    w, h = p.width, p.height + legend_h
    xs = [x for s in p.series for x, y in zip(s.x, s.y, strict=True)
          if _ok(x, p.xlog) and _ok(y, p.ylog)]
    ys = [y for s in p.series for x, y in zip(s.x, s.y, strict=True)
          if _ok(x, p.xlog) and _ok(y, p.ylog)]
    ys += [v for b in p.bands for v in (b.y0, b.y1) if _ok(v, p.ylog)]
    if p.hline is not None:
        ys.append(p.hline)
    if not xs or not ys:
        return f'<svg width="{w}" height="60"><text x="10" ' \
               f'y="30" font-size="13">{esc(p.title)}: no data to plot</text></svg>'
    X = _Axis(xs, p.xlog, left, p.width - right)
    Y = _Axis(ys, p.ylog, p.height - bottom, top)
    out = [f'<svg width="{w}" height="{h}" '
           f'viewBox="0 0 {w} {h}" font-family="system-ui,sans-serif" font-size="11">',
           f'<rect x="{left}" y="{top}" width="{p.width - left - right}" '
           f'height="{p.height - bottom - top}" fill="#fff" stroke="#99a"/>']
    if p.title:
        out.append(f'<text x="{left}" y="16" font-size="13" font-weight="600">'
                   f'{esc(p.title)}</text>')
    clip = f"clip{next(_IDS)}"
    out.append(f'<clipPath id="{clip}"><rect x="{left}" y="{top}" '
               f'width="{p.width - left - right}" height="{p.height - bottom - top}"/></clipPath>')
    for t in X.ticks():
        x = X(t)
        out.append(f'<line x1="{x:.1f}" y1="{top}" x2="{x:.1f}" y2="{p.height - bottom}" '
                   f'stroke="#eceef3"/><text x="{x:.1f}" y="{p.height - bottom + 14}" '
                   f'text-anchor="middle">{_label(t)}</text>')
    for t in Y.ticks():
        y = Y(t)
        out.append(f'<line x1="{left}" y1="{y:.1f}" x2="{p.width - right}" y2="{y:.1f}" '
                   f'stroke="#eceef3"/><text x="{left - 4}" y="{y + 4:.1f}" '
                   f'text-anchor="end">{_label(t)}</text>')
    out.append(f'<text x="{(left + p.width - right) / 2}" y="{p.height - 8}" '
               f'text-anchor="middle">{esc(p.xlabel)}</text>')
    out.append(f'<text transform="translate(13 {(top + p.height - bottom) / 2}) rotate(-90)" '
               f'text-anchor="middle">{esc(p.ylabel)}</text>')
    g = [f'<g clip-path="url(#{clip})">']
    for b in p.bands:
        if not _ok(b.y1, p.ylog):
            continue  # the whole interval is below a log axis: nothing to draw
        y0 = Y.a if b.y0 is None or not _ok(b.y0, p.ylog) else Y(b.y0)
        y1 = Y(b.y1)
        g.append(f'<rect x="{left}" y="{min(y0, y1):.1f}" width="{p.width - left - right}" '
                 f'height="{max(abs(y0 - y1), 1.5):.1f}" fill="{b.color}" opacity="0.18"/>')
    if p.hline is not None:
        g.append(f'<line x1="{left}" x2="{p.width - right}" y1="{Y(p.hline):.1f}" '
                 f'y2="{Y(p.hline):.1f}" stroke="#444" stroke-width="0.8"/>')
    for gd in p.guides:
        x1, x2 = 10 ** X.lo, 10 ** X.hi
        pts = [(x, gd.y0 * (x / gd.x0) ** gd.slope) for x in (x1, x2)]
        g.append(f'<line x1="{X(pts[0][0]):.1f}" y1="{Y(pts[0][1]):.1f}" '
                 f'x2="{X(pts[1][0]):.1f}" y2="{Y(pts[1][1]):.1f}" stroke="{PALETTE["guide"]}" '
                 f'stroke-dasharray="2 3"/>')
    for s in p.series:
        valid = [(x, y, e) for x, y, e in zip(s.x, s.y, s.err or [None] * len(s.x), strict=True)
                 if _ok(x, p.xlog) and _ok(y, p.ylog)]
        dash = ' stroke-dasharray="5 3"' if s.dashed else ""
        if len(valid) > 1:
            path = " ".join(f"{'M' if i == 0 else 'L'}{X(x):.1f},{Y(y):.1f}"
                            for i, (x, y, _) in enumerate(valid))
            g.append(f'<path d="{path}" fill="none" stroke="{s.color}" stroke-width="1.8"'
                     f'{dash}/>')
        for xv, yv, e in valid:
            x, y = X(xv), Y(yv)
            if e is not None and math.isfinite(e) and e > 0:
                y_lo = Y(yv - e) if _ok(yv - e, p.ylog) else Y.a
                g.append(f'<line x1="{x:.1f}" x2="{x:.1f}" y1="{y_lo:.1f}" '
                         f'y2="{Y(yv + e):.1f}" stroke="{s.color}" stroke-width="1"/>')
            g.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="2.8" fill="{s.color}">'
                     f'<title>{esc(s.label)}: x={xv:.4g}, y={yv:.4g}</title></circle>')
    g.append("</g>")
    out += g
    ly = p.height + 4
    for s in p.series:
        dash = ' stroke-dasharray="5 3"' if s.dashed else ""
        out.append(f'<line x1="{left}" x2="{left + 22}" y1="{ly + 6}" y2="{ly + 6}" '
                   f'stroke="{s.color}" stroke-width="2"{dash}/><text x="{left + 28}" '
                   f'y="{ly + 10}">{esc(s.label)}</text>')
        ly += 16
    for b in p.bands:
        out.append(f'<rect x="{left}" y="{ly + 1}" width="22" height="10" fill="{b.color}" '
                   f'opacity="0.3"/><text x="{left + 28}" y="{ly + 10}">{esc(b.label)}</text>')
        ly += 16
    for gd in p.guides:
        out.append(f'<line x1="{left}" x2="{left + 22}" y1="{ly + 6}" y2="{ly + 6}" '
                   f'stroke="{PALETTE["guide"]}" stroke-dasharray="2 3"/><text x="{left + 28}" '
                   f'y="{ly + 10}">{esc(gd.label)}</text>')
        ly += 16
    out.append("</svg>")
    return "\n".join(out)


def bars(values: list[int], title: str, xlabel: str = "p-value", width: int = 260,
         height: int = 130, expected: float | None = None) -> str:
    """A histogram over [0, 1] in len(values) equal bins; ``expected`` draws the uniform count."""
    n = len(values)
    top = max(max(values, default=0), expected or 0, 1)
    left, bottom, head = 30, 28, 18
    bw = (width - left - 8) / max(n, 1)
    out = [f'<svg width="{width}" height="{height}" '
           f'font-family="system-ui,sans-serif" font-size="10">',
           f'<text x="{left}" y="12" font-size="11" font-weight="600">{esc(title)}</text>']
    for i, v in enumerate(values):
        bh = (height - bottom - head) * v / top
        out.append(f'<rect x="{left + i * bw + 1:.1f}" y="{height - bottom - bh:.1f}" '
                   f'width="{bw - 2:.1f}" height="{bh:.1f}" fill="#1f5fbf"><title>{v}</title>'
                   f'</rect>')
    if expected is not None:
        y = height - bottom - (height - bottom - head) * expected / top
        out.append(f'<line x1="{left}" x2="{width - 8}" y1="{y:.1f}" y2="{y:.1f}" '
                   f'stroke="#d9480f" stroke-dasharray="3 2"/>')
    out.append(f'<text x="{left - 3}" y="{head + 8}" text-anchor="end">{top:g}</text>'
               f'<text x="{left}" y="{height - bottom + 12}">0</text>'
               f'<text x="{width - 8}" y="{height - bottom + 12}" text-anchor="end">1</text>'
               f'<text x="{(left + width) / 2}" y="{height - 4}" text-anchor="middle">'
               f'{esc(xlabel)}</text></svg>')
    return "\n".join(out)
