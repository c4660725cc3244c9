"""HTML pieces: escaping, numbers that carry their source, tables, badges, the page shell.

The shell's Content-Security-Policy allows data: images and inline styles and scripts only, so
a page can make no request at all; its one script records (for the tests, in ``<body>``'s
data attributes) how many images decoded and any request the policy blocked."""

from __future__ import annotations

import html
import math
from collections.abc import Iterable, Sequence

from oracle.report.data import Ref

CSP = ("default-src 'none'; img-src data:; style-src 'unsafe-inline'; "
       "script-src 'unsafe-inline'; form-action 'none'; base-uri 'none'")

STYLE = """
body{font:14px/1.45 system-ui,sans-serif;margin:0 auto;max-width:1180px;padding:16px 24px;
color:#1d2330;background:#fbfbfd}
h1{font-size:24px;margin:8px 0}h2{font-size:18px;margin:28px 0 8px;border-bottom:1px solid #ccd}
h3{font-size:15px;margin:16px 0 6px}
table{border-collapse:collapse;margin:6px 0 12px}
td,th{padding:3px 9px;border-bottom:1px solid #e2e4ea;
text-align:left;vertical-align:top}th{background:#eef0f5;font-weight:600}
td.n,th.n{text-align:right;font-variant-numeric:tabular-nums}td.n{white-space:nowrap}
.badge{display:inline-block;padding:2px 10px;border-radius:10px;font-weight:700;color:#fff}
.pass{background:#1f8a4c}.fail{background:#c62828}.none{background:#888}
.note{color:#556;font-size:12.5px;max-width:900px}.src{color:#778;font-size:11.5px}
.row{display:flex;flex-wrap:wrap;gap:18px;align-items:flex-start}
figure{margin:0}figcaption{font-size:12px;color:#445;max-width:420px}
img.px{image-rendering:pixelated;width:192px;height:auto;display:block}
.cmp{position:relative;display:inline-block;width:240px}.cmp img{width:240px;
image-rendering:pixelated;display:block}.cmp .over{position:absolute;left:0;top:0;
clip-path:inset(0 50% 0 0)}.cmp:hover .over{visibility:hidden}
.cmp input{width:240px;margin:4px 0 0}
code{background:#eef0f5;padding:0 3px;border-radius:3px}
"""

CHECK_SCRIPT = """
(function(){const b=document.body;b.dataset.violations='0';
document.addEventListener('securitypolicyviolation',e=>{
b.dataset.violations=String(+b.dataset.violations+1);
b.dataset.blocked=(b.dataset.blocked||'')+' '+e.blockedURI;});
window.addEventListener('load',()=>{const imgs=[...document.images];
b.dataset.images=String(imgs.length);
b.dataset.imagesDecoded=String(imgs.filter(i=>i.complete&&i.naturalWidth>0).length);
b.dataset.ready='1';});})();
"""


def esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def fmt(value: float | int | None, spec: str = ".3g") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    if isinstance(value, bool):
        return str(value)
    return format(value, spec)


def num(ref: Ref | None, spec: str = ".3g", scale: float = 1.0, suffix: str = "") -> str:
    """A number from a file: shown formatted, with its exact value, source, scale (e.g. 100 for
    a percentage) and format in attributes, so a test can check the page against the file."""
    if ref is None or ref.value is None:
        return '<span class="num">–</span>'
    v = ref.value
    scaled = isinstance(v, int | float) and not isinstance(v, bool) and scale != 1.0
    shown = fmt(v * scale if scaled else v, spec)
    return (f'<span class="num" data-src="{esc(ref.src)}" data-value="{esc(repr(v))}" '
            f'data-scale="{scale!r}" data-format="{esc(spec)}">{esc(shown)}{esc(suffix)}</span>')


def interval(ref: Ref | None, spec: str = ".3g", scale: float = 1.0) -> str:
    if ref is None or ref.value is None:
        return "–"
    return f"[{num(ref[0], spec, scale)}, {num(ref[1], spec, scale)}]"


def status_cell(passed: bool) -> str:
    """A table row's own verdict: "ok", or a bold FAIL that stands out in a long table."""
    return "ok" if passed else "<b>FAIL</b>"


def badge(passed: bool | None) -> str:
    if passed is None:
        return '<span class="badge none">NOT RUN</span>'
    word = "PASS" if passed else "FAIL"
    return f'<span class="badge {word.lower()}">{word}</span>'


def table(head: Sequence[str], rows: Iterable[Sequence[str]], numeric: Sequence[int] = ()) -> str:
    """Cells are HTML already (escape text with esc)."""
    cls = lambda i: ' class="n"' if i in numeric else ""  # noqa: E731
    out = ["<table><tr>" + "".join(f"<th{cls(i)}>{h}</th>" for i, h in enumerate(head)) + "</tr>"]
    for row in rows:
        out.append("<tr>" + "".join(f"<td{cls(i)}>{c}</td>" for i, c in enumerate(row)) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def source(*files: str) -> str:
    return '<div class="src">from ' + ", ".join(f"<code>{esc(f)}</code>" for f in files) + "</div>"


def page(title: str, body: str) -> str:
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{CSP}">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{esc(title)}</title><style>{STYLE}</style></head>
<body>
{body}
<script>{CHECK_SCRIPT}</script>
</body></html>
"""
