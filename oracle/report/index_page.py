"""The index page: a badge per scene, the calibration, the chi-square grid (p-values over it,
observed against expected for kept and failing points), the MIS and alias-table checks, the
stiff-case table, the defect catalogue and the provenance of the run."""

from __future__ import annotations

import math

import numpy as np

from oracle.report.data import (
    CALIBRATE,
    CHECKS,
    CHI2,
    CHI2_TABLES_DIR,
    MUTANTS,
    PROVENANCE,
    STRESS,
    VALIDATE,
    Ref,
    ReportData,
)
from oracle.report.html import badge, esc, interval, num, page, source, status_cell, table
from oracle.report.images import DIVERGING, colorbar, colormap, img, png_uri
from oracle.report.svgplot import bars


def _not_run(what: str, file: str, how: str) -> str:
    return (f"<p>{esc(what)} not in this report (no <code>{esc(file)}</code>): "
            f"<code>{esc(how)}</code>, then run <code>vpt report</code> again.</p>")


def scenes_section(data: ReportData) -> str:
    rows = []
    for name in data.scene_names():
        v = data.scene(data.validate, name)
        c = data.scene(data.converge, name)
        ver = v["verdict"] if v is not None else None
        fit = c["curves"]["vulkan"].get("fit_relmse_time") if c is not None else None
        rows.append((
            badge(v.value["passed"] if v is not None else None),
            f'<a href="{esc(name)}.html">{esc(name)}</a>',
            num(ver["p_value"]) if ver else "–",
            (num(ver["rel_bias"], "+.3f", 100, " %") + " "
             + interval(ver["rel_bias_ci"], "+.3f", 100)) if ver else "–",
            num(ver["rel_mdb_image"], ".2f", 100, " %") if ver else "–",
            (num(fit["slope"], "+.2f") if fit and fit.value else "–"),
            esc("; ".join(v.value["failures"])) if v is not None else "",
        ))
    suite = ""
    if data.validate is not None:
        suite = (f'<p>Suite {badge(data.validate.value["passed"])} at family-wise level '
                 f'{num(data.validate["alpha"], "g")} (Šidák: '
                 f'{num(data.validate["scene_alpha"], ".3g")} per scene).</p>')
    return ("<h2>Scenes</h2>" + suite
            + table(["", "scene", "p-value", "relative bias [95 %]", "detectable bias",
                     "relMSE slope vs time", "failures"], rows, numeric=(2, 4, 5))
            + source(VALIDATE, "converge/converge.json"))


def _p_cell(rec: Ref | None) -> str:
    """A grid cell coloured by -log10 p against -log10 of its level: dark = far from failing;
    bright = near it; red outline = failed."""
    if rec is None:
        return '<td class="n" style="background:#eee;color:#999">–</td>'
    d = rec.value
    p, level = d["p_value"], d["level"]
    if p is None or not (p > 0):
        t = 1.0
    else:
        t = min(1.0, -math.log10(p) / -math.log10(level))
    r, g, b = (int(c) for c in colormap(np.array([0.15 + 0.85 * t]))[0])
    ink = "#000" if t > 0.55 else "#fff"
    edge = "outline:2px solid #c62828;" if not d["passed"] else ""
    return (f'<td class="n" style="background:rgb({r},{g},{b});color:{ink};{edge}">'
            f'{num(rec["p_value"], ".2g")}</td>')


def _p_grids(recs: list[Ref]) -> str:
    """p-values over roughness x incidence, one small table per lobe and material."""
    # The axes are the grid's own values, read off the records (the report imports no
    # shader-check code): roughness down, incidence across.
    roughness_rows = sorted({r.value["point"]["roughness"] for r in recs} - {None})
    theta_columns = sorted({r.value["point"]["theta_deg"] for r in recs})
    by_block: dict[str, dict[tuple[float | None, float], Ref]] = {}
    for r in recs:
        pt = r.value["point"]
        block = pt["lobe"] if pt["lobe"] != "combined" else (
            f'combined, metallic {pt["metallic"]:g}, {pt["colour"]}')
        by_block.setdefault(block, {})[(pt["roughness"], pt["theta_deg"])] = r
    out = []
    for block, cells in by_block.items():
        rows = [r for r in roughness_rows if any((r, t) in cells for t in theta_columns)]
        if not rows:  # the diffuse lobe: no roughness axis
            rows = [None]
        body = []
        for rough in rows:
            label = "any" if rough is None else f"{rough:g}"
            body.append(f"<tr><th>{label}</th>"
                        + "".join(_p_cell(cells.get((rough, t))) for t in theta_columns)
                        + "</tr>")
        head = "".join(f'<th class="n">{t:g}°</th>' for t in theta_columns)
        out.append(f"<figure><table><tr><th>roughness \\ θ</th>{head}</tr>{''.join(body)}"
                   f"</table><figcaption>{esc(block)}</figcaption></figure>")
    return '<div class="row">' + "".join(out) + "</div>"


def _table_maps(data: ReportData, rec: Ref) -> str | None:
    """Observed, expected and the Pearson residual (o - e) / sqrt(e) of one point's histogram
    (rows: log angle from the lobe axis; columns: azimuth)."""
    tables = data.chi2_tables(rec.value["dump"]) if rec.value.get("dump") else None
    if tables is None:
        return None
    obs, exp = tables["observed"], tables["expected"]
    top = max(float(exp.max()), 1e-30)
    with np.errstate(divide="ignore", invalid="ignore"):
        resid = np.where(exp > 0, (obs - exp) / np.sqrt(exp), np.nan)
    figs = [img(png_uri(colormap(obs / top)), "observed counts"),
            img(png_uri(colormap(exp / top)), "expected counts"),
            img(png_uri(colormap(0.5 + resid / 8.0, DIVERGING)), "Pearson residuals")]
    caps = ("observed", "expected", "(o − e) / √e")
    cells = "".join(f"<figure>{f}<figcaption>{c}</figcaption></figure>"
                    for f, c in zip(figs, caps, strict=True))
    return (f"<h3>{esc(rec.value['key'])}: p = {num(rec['p_value'])}, statistic "
            f"{num(rec['statistic'], '.1f')} on {num(rec['dof'], 'd')} dof</h3>"
            f'<div class="row">{cells}<figure>{colorbar("0", "max", label="count")}'
            f'<br>{colorbar("−4", "+4", DIVERGING, "residual")}</figure></div>')


def chi2_section(data: ReportData) -> str:
    if data.chi2 is None:
        return "<h2>BRDF sampling: chi-square grid</h2>" + _not_run(
            "The chi-square grid", CHI2, "vpt chi2 --json DIR/chi2.json")
    recs = list(data.chi2)
    failed = [r for r in recs if not r.value["passed"]]
    rows = [(status_cell(r.value["passed"]), esc(r.value["key"]),
             num(r["p_value"]), num(r["level"], ".3g"), num(r["statistic"], ".1f"),
             num(r["dof"], "d")) for r in recs]
    shown = [m for m in (_table_maps(data, r) for r in failed
                         + [r for r in recs if r.value["passed"]]) if m]
    extent = ("the whole grid" if len(recs) == 185 else
              f"{len(recs)} of its 185 points (grey: not run; `vpt report` without --quick "
              "runs them all)")
    return (f"<h2>BRDF sampling: chi-square grid {badge(not failed)}</h2>"
            f"<p>{len(recs) - len(failed)} of {len(recs)} points pass at the per-point level "
            f"(Šidák over the whole 185-point grid); this run covers {esc(extent)}. Cells: the "
            "p-value, coloured by −log10 p over −log10 of the level (bright: near failing; "
            "outlined: failed).</p>"
            + _p_grids(recs)
            + "<h3>Observed against expected</h3>"
            + ("".join(shown) if shown else "<p>No tables kept (vpt chi2 --keep-tables).</p>")
            + "<details><summary>Every point</summary>"
            + table(["", "point", "p-value", "level", "statistic", "dof"], rows,
                    numeric=(2, 3, 4, 5)) + "</details>"
            + source(CHI2, CHI2_TABLES_DIR + "/*.npz"))


def checks_section(data: ReportData) -> str:
    title = "MIS weights and environment sampling"
    if data.checks is None:
        return f"<h2>{title}</h2>" + _not_run(
            "The MIS and alias-table checks", CHECKS, "vpt checks --json DIR/checks.json")
    recs = list(data.checks["checks"])
    failed = sum(not r.value["passed"] for r in recs)
    rows = [(status_cell(r.value["passed"]), esc(r.value["group"]),
             esc(r.value["case"]), esc(r.value["name"]), num(r["worst"], ".3g"),
             esc(r.value["summary"])) for r in recs]
    return (f"<h2>{title} {badge(failed == 0)}</h2>"
            f"<p>{len(recs) - failed} of {len(recs)} checks pass: the power heuristic and the "
            "NEE / miss / continuation code that feeds it at 200k random shading points; per "
            f"environment map ({num(data.checks['env_samples'], 'd')} samples, family level "
            f"{num(data.checks['env_alpha'], 'g')}, Šidák per map "
            f"{num(data.checks['env_level'], '.3g')}) the alias table's implied pmf, texel and "
            "direction chi-square, the pdf's integral over the sphere and the pointwise pdf. "
            "<i>worst</i> is each check's headline figure (its worst error, or a p-value).</p>"
            + table(["", "group", "case", "check", "worst", "what was measured"], rows,
                    numeric=(4,))
            + source(CHECKS))


def stress_section(data: ReportData) -> str:
    title = "Stiff and extreme cases"
    if data.stress is None:
        return f"<h2>{title}</h2>" + _not_run(
            "The stiff-case table", STRESS, "vpt stress --json DIR/stress.json")
    recs = list(data.stress["cases"])
    failed = sum(not r.value["passed"] for r in recs)
    rows = []
    for r in recs:
        d = r.value
        status = status_cell(d["passed"]) + (
            " (expected failure, detected)" if d["expected_failure"] and d["detected"] else "")
        energy = r.get("energy")
        e = (f'{num(energy["measured"], ".6g")} vs {num(energy["expected"], ".6g")}'
             if energy is not None and energy.value is not None else "–")
        rows.append((status, esc(d["name"]), esc(d["group"]), esc(" + ".join(d["judged_by"])),
                     num(r["p_value"]), num(r["mdb"], ".2f", 100, " %"),
                     f'{num(r["nan"], "d")} / {num(r["inf"], "d")} / {num(r["negative"], "d")}',
                     e, esc(d["stresses"])))
    total = data.stress.value.get("battery_cases")
    if data.stress.value.get("only"):
        run = f"the {len(recs)} chosen of the battery's {total or '?'} cases"
    elif data.stress.value["quick"]:
        run = "the representative part (--quick)"
    else:
        run = "every case"
    return (f"<h2>{title} {badge(failed == 0)}</h2>"
            f"<p>{len(recs) - failed} of {len(recs)} cases pass ({esc(run)}; "
            f"{num(data.stress['tests'], 'd')} tests at family level "
            f"{num(data.stress['battery_alpha'], 'g')}, Šidák "
            f"{num(data.stress['test_alpha'], '.3g')} each). <i>agreement</i> is "
            "<code>vpt validate</code> against Mitsuba; <i>energy</i> a closed form; "
            "<i>vulkan_only</i> an A/B test of the pass against itself where Mitsuba cannot "
            "be the judge (docs/stress.md says why). "
            "Expected failures are power demonstrations: they pass when the bias is detected.</p>"
            + table(["", "case", "group", "judged by", "p-value", "detectable bias",
                     "NaN / Inf / negative", "energy", "what it stresses"], rows,
                    numeric=(4, 5, 6))
            + source(STRESS))


def mutants_section(data: ReportData) -> str:
    if data.mutants is None:
        return "<h2>Defect catalogue</h2>" + _not_run(
            "The defect catalogue", MUTANTS, "vpt mutants --json DIR/mutants.json "
            "(or vpt report --with-mutants)")
    ms = list(data.mutants["mutants"])
    caught = sum(m.value["caught_by"] is not None for m in ms)
    rows = [(esc(m.value["name"]), esc(m.value["file"]), esc(m.value["description"]),
             esc(m.value["caught_by"] or "NOT CAUGHT"), num(m["p_value"]),
             num(m["seconds"], ".1f", 1, " s")) for m in ms]
    return (f"<h2>Defect catalogue {badge(caught == len(ms))}</h2>"
            f"<p>{caught} of {len(ms)} deliberate shader bugs caught.</p>"
            + table(["defect", "file", "what it breaks", "caught by", "p-value", "time"], rows,
                    numeric=(4, 5))
            + source(MUTANTS))


def calibration_section(data: ReportData) -> str:
    if data.calibrate is None:
        return "<h2>Calibration (A/A)</h2>" + _not_run(
            "The calibration", CALIBRATE, "vpt calibrate --json DIR/calibrate.json")
    out = ["<h2>Calibration (A/A)</h2>",
           '<p class="note">The verdict run with a renderer against itself (disjoint seeds): '
           "its p-values should be uniform and its false-alarm rate at most its level. Dashed: "
           f"the count a uniform histogram expects. {num(data.calibrate['pairs'], 'd')} pairs "
           f"per scene at {num(data.calibrate['scale'], 'g')} times the validate budget's "
           "spp.</p>"]
    rows = []
    figs = []
    for c in data.calibrate["calibrations"]:
        d = c.value
        rows.append((esc(d["scene"]), esc(d["renderer"]),
                     f'{num(c["false_alarms"], "d")} / {num(c["pairs"], "d")}',
                     interval(c["false_alarm_ci95"], ".3f"), num(c["alpha"], ".3g"),
                     num(c["image_uniformity"]["ks_p"]), num(c["tile_uniformity"]["ks_p"]),
                     num(c["scene_uniformity"]["ks_p"])))
        for key, title in (("scene_uniformity", "scene p"), ("tile_uniformity", "tile p"),
                           ("pixel_uniformity", "pixel p")):
            u = d.get(key, {})
            if u.get("n"):
                hist = u["histogram"]
                figs.append(bars(hist, f'{d["scene"]} {d["renderer"]}: {title} (n {u["n"]})',
                                 expected=u["n"] / len(hist)))
    battery = [(esc(r), f'{num(b["false_alarms"], "d")} / {num(b["runs"], "d")}',
                interval(b["ci95"], ".3f")) for r, b in data.calibrate["battery"].items()]
    out.append(table(["scene", "renderer", "false alarms", "95 % interval", "level",
                      "KS p image", "KS p tile", "KS p scene (one-sided)"], rows,
                     numeric=(2, 4, 5, 6, 7)))
    out.append(f'<div class="row">{"".join(figs)}</div>')
    out.append("<h3>Battery (a run fails when any scene does)</h3>"
               + table(["renderer", "runs with a false alarm", "95 % interval"], battery))
    out.append(source(CALIBRATE))
    return "\n".join(out)


def size_section(data: ReportData) -> str:
    """What each step ran at the size this report was made at (the quick subset says so), and
    the seconds each step took."""
    settings = data.provenance["settings"] if data.provenance is not None else None
    report_size = settings.get("size") if settings is not None else None
    if report_size is None:
        return ""
    quick = report_size.value["name"] == "quick"
    seconds = settings.get("step_seconds")
    run = settings.value.get("commands", {})
    rows = []
    for s in report_size["steps"]:
        step = s.value["step"]
        t = seconds.get(step) if seconds is not None else None
        what = esc(s.value["summary"]) + ("" if step in run else " (not run: <code>--steps"
                                          "</code> / <code>--with-mutants</code>)")
        rows.append((esc(step), what,
                     num(t["wall_s"], ".1f", 1, " s") if t is not None else "–",
                     num(t["cpu_s"], ".1f", 1, " s") if t is not None else "–"))
    head = ('<p class="note"><b>This is the quick subset</b> (<code>vpt report --quick</code>, '
            "what <code>make run</code> writes): every section is here, each at the size "
            "below; <code>vpt report</code> without <code>--quick</code> is the full record."
            "</p>" if quick else '<p class="note">The full record: every step at full size.</p>')
    return (f"<h2>Size of this report: {esc(report_size.value['name'])}</h2>" + head
            + table(["step", "what it ran", "wall", "CPU (all threads)"], rows, numeric=(2, 3))
            + '<p class="note">Seconds of the steps as run for these files (a step whose '
              "file was already up to date keeps the seconds of the run that made it).</p>"
            + source(PROVENANCE))


def provenance_section(data: ReportData) -> str:
    if data.provenance is None:
        return "<h2>Provenance</h2><p>No <code>provenance.json</code>.</p>"

    def rows(ref: Ref, prefix: str = "") -> list[tuple[str, str]]:
        out = []
        for k, v in ref.items():
            if isinstance(v.value, dict):
                out += rows(v, f"{prefix}{k}.")
            elif isinstance(v.value, int | float) and not isinstance(v.value, bool):
                out.append((esc(prefix + k), num(v, "g")))
            else:
                out.append((esc(prefix + k), f"<code>{esc(v.value)}</code>"))
        return out

    return ("<h2>Provenance</h2>" + table(["", ""], rows(data.provenance))
            + source(PROVENANCE))


def index_page(data: ReportData) -> str:
    missing = ""
    if data.missing:
        missing = ('<p class="note">Not in this report: '
                   + ", ".join(f"<code>{esc(m)}</code>" for m in data.missing) + ".</p>")
    body = ("<h1>vpt report: is the Vulkan path tracer unbiased?</h1>" + missing
            + size_section(data) + scenes_section(data) + calibration_section(data)
            + chi2_section(data) + checks_section(data) + stress_section(data)
            + mutants_section(data) + provenance_section(data))
    return page("vpt report", body)
