"""The index page: a badge per scene, the chi-square grid, the defect catalogue, the
calibration and the provenance of the run."""

from __future__ import annotations

from oracle.report.data import CALIBRATE, CHI2, MUTANTS, PROVENANCE, VALIDATE, Ref, ReportData
from oracle.report.html import badge, esc, interval, num, page, source, table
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


def chi2_section(data: ReportData) -> str:
    if data.chi2 is None:
        return "<h2>BRDF sampling: chi-square grid</h2>" + _not_run(
            "The chi-square grid", CHI2, "vpt chi2 --json DIR/chi2.json")
    recs = list(data.chi2)
    failed = sum(not r.value["passed"] for r in recs)
    rows = [("ok" if r.value["passed"] else "<b>FAIL</b>", esc(r.value["key"]),
             num(r["p_value"]), num(r["level"], ".3g"), num(r["statistic"], ".1f"),
             num(r["dof"], "d")) for r in recs]
    return (f"<h2>BRDF sampling: chi-square grid {badge(failed == 0)}</h2>"
            f"<p>{len(recs) - failed} of {len(recs)} points pass at the per-point level (Šidák "
            "over the whole 185-point grid).</p>"
            + table(["", "point", "p-value", "level", "statistic", "dof"], rows,
                    numeric=(2, 3, 4, 5))
            + source(CHI2))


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
           "the count a uniform histogram expects.</p>"]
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
            + scenes_section(data) + calibration_section(data) + chi2_section(data)
            + mutants_section(data) + provenance_section(data))
    return page("vpt report", body)
