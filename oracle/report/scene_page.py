"""One scene's page: the verdict, error against time and sample count, equal-time images, the
validate maps, the firefly clamp and the sampler comparison — each section from its files."""

from __future__ import annotations

import math

import numpy as np

from oracle.report import images as im
from oracle.report.data import CONVERGE, CONVERGE_DIR, MAPS_DIR, VALIDATE, Ref, ReportData
from oracle.report.html import badge, esc, fmt, interval, num, page, source, table
from oracle.report.svgplot import PALETTE, Band, Guide, Plot, Series, render

LABELS = {"vulkan": "Vulkan (Sobol + blue noise)", "vulkan_denoised": "Vulkan + OIDN",
          "mitsuba": "Mitsuba", "vulkan_pcg": "Vulkan (PCG)"}
TIME_CURVES = ("vulkan", "vulkan_denoised", "mitsuba")
Z_RANGE = 4.0  # the z map's colour range, in standard errors
Q_DECADES = 4.0  # the q map shows -log10(q) from 0 to this


def _values(curve: Ref, key: str) -> list[float]:
    return [p.value[key] if p.value[key] is not None else float("nan") for p in curve["points"]]


def _series(curve: Ref, name: str, xkey: str, ykey: str, errkey: str | None,
            sqrt: bool = False) -> Series:
    x, y = _values(curve, xkey), _values(curve, ykey)
    err = _values(curve, errkey) if errkey else None
    if sqrt:  # RMSE: the error bar of sqrt(m) is se / (2 sqrt(m))
        y = [math.sqrt(v) if v > 0 else float("nan") for v in y]
        err = [e / (2 * v) if err and v > 0 else float("nan") for e, v in zip(err or [], y,
                                                                          strict=False)]
    return Series(LABELS.get(name, name), x, y, err, PALETTE.get(name, "#333"),
                  dashed=name == "vulkan_denoised")


def _floor_band(curve: Ref, name: str) -> Band:
    f = curve["bias_floor"].value
    lo, hi = f["rel_bias2_ci"]
    return Band(lo if lo and lo > 0 else None, hi, PALETTE.get(name, "#333"),
                f"bias floor, {LABELS.get(name, name)}: {fmt(f['rel_bias2'])} "
                f"[{fmt(lo)}, {fmt(hi)}]")


def _reference_band(c: Ref, key: str = "relmse", sqrt: bool = False) -> list[Band]:
    """The reference's own error (its noise: subtracted from every point, so a point far above
    it is a measurement of the renderer, not of the reference)."""
    v = c["reference"].value.get(key)
    if v is None or not v > 0:
        return []
    shown = math.sqrt(v) if sqrt else v
    return [Band(None, shown, "#666666",
                 f"the reference's own {'RMSE' if sqrt else key.replace('relmse', 'relMSE')}: "
                 f"{fmt(shown)}")]


def _guide(curve: Ref, xkey: str, ykey: str, slope: float, label: str) -> list[Guide]:
    pts = [(p.value[xkey], p.value[ykey]) for p in curve["points"]
           if p.value[ykey] is not None and p.value[ykey] > 0]
    return [Guide(slope, pts[0][0], pts[0][1], label)] if pts else []


def verdict_section(v: Ref | None) -> str:
    if v is None:
        return "<h2>Verdict</h2><p>Not validated (no entry in <code>validate.json</code>).</p>"
    ver = v["verdict"]
    rows = [
        ("p-value (Šidák over image, tile, pixel levels)", num(ver["p_value"])),
        ("this scene's level α (Šidák share of the suite's)", num(v["alpha"])),
        ("estimated relative bias (luminance, image level)",
         num(ver["rel_bias"], "+.3f", 100, " %") + " " + interval(ver["rel_bias_ci"], "+.3f", 100)
         + " %"),
        ("minimum detectable bias, image", num(ver["rel_mdb_image"], ".2f", 100, " %")),
        ("minimum detectable bias, 16×16 tile (median, p90)",
         num(ver["rel_mdb_tile_median"], ".1f", 100, " %") + ", "
         + num(ver["rel_mdb_tile_p90"], ".1f", 100, " %")),
        ("NaN / Inf / negative samples (counted in the shader)",
         " / ".join(num(v["shader_invalid"][k], "d") for k in ("nan", "inf", "negative"))),
        ("non-finite replicate pixels, Vulkan / Mitsuba",
         num(ver["nonfinite"]["a"], "d") + " / " + num(ver["nonfinite"]["b"], "d")),
        ("negative replicate pixels, Vulkan / Mitsuba",
         num(ver["negative"]["a"], "d") + " / " + num(ver["negative"]["b"], "d")),
        ("replicates × spp, Vulkan / Mitsuba",
         f'{num(v["settings"]["replicates"], "d")} × {num(v["settings"]["vulkan"]["spp"], "d")}'
         f' / {num(v["settings"]["reference_replicates"], "d")} × '
         f'{num(v["settings"]["mitsuba"]["spp"], "d")}'),
    ]
    levels = table(["level", "p-value", "tests", "smallest detectable bias", "worst at"],
                   [(esc(lv.value["level"]), num(lv["p_value"]), num(lv["tests"], "d"),
                     num(lv["rel_mdb"], ".2f", 100, " %"), esc(lv.value["worst"]["index"]))
                    for lv in ver["levels"]], numeric=(1, 2, 3))
    failures = "".join(f"<li>{esc(f)}</li>" for f in v.value["failures"])
    return (f'<h2>Verdict {badge(v.value["passed"])}</h2>'
            + table(["", ""], [(esc(a), b) for a, b in rows])
            + (f"<p><b>Why it failed:</b></p><ul>{failures}</ul>" if failures else "")
            + levels
            + '<p class="note">The scene fails when its p-value is at or below α, or when any '
              "replicate holds a NaN / Inf. The bias interval is 95 %; the detectable bias is "
              "the smallest uniform relative bias this run had power to see.</p>"
            + source(VALIDATE))


def convergence_section(c: Ref | None) -> str:
    if c is None:
        return ("<h2>Error against run time</h2><p>Not measured (no entry in "
                "<code>converge/converge.json</code>).</p>")
    curves = c["curves"]
    raw = curves["vulkan"]
    p1 = Plot("seconds of sampling (median per replicate)", "relMSE against the reference",
              "relMSE against run time",
              series=[_series(curves[k], k, "seconds", "relmse", "relmse_se")
                      for k in TIME_CURVES],
              bands=[_floor_band(curves[k], k) for k in ("vulkan", "vulkan_denoised")]
              + _reference_band(c),
              guides=_guide(raw, "seconds", "relmse", -1.0, "slope −1 (unbiased Monte Carlo)"))
    p2 = Plot("seconds of sampling (median per replicate)", "RMSE (linear radiance)",
              "RMSE against run time",
              series=[_series(curves[k], k, "seconds", "mse", "mse_se", sqrt=True)
                      for k in TIME_CURVES],
              bands=_reference_band(c, "mse", sqrt=True),
              guides=_guide(raw, "seconds", "rmse", -0.5, "slope −1/2"))
    p3 = Plot("samples per pixel", "relMSE against the reference", "relMSE against sample count",
              series=[_series(curves[k], k, "spp", "relmse", "relmse_se") for k in TIME_CURVES],
              bands=[_floor_band(curves[k], k) for k in ("vulkan", "vulkan_denoised")]
              + _reference_band(c),
              guides=_guide(raw, "spp", "relmse", -1.0, "slope −1"))
    rows = []
    for name, curve in curves.items():
        fit_t, fit_n = curve.get("fit_relmse_time"), curve.get("fit_relmse_spp")
        floor = curve["bias_floor"]
        rows.append((
            esc(LABELS.get(name, name)),
            (num(fit_t["slope"], "+.2f") + " " + interval(fit_t["slope_ci"], "+.2f"))
            if fit_t and fit_t.value else "–",
            (num(fit_n["slope"], "+.2f") + " " + interval(fit_n["slope_ci"], "+.2f"))
            if fit_n and fit_n.value else "–",
            num(floor["rel_bias2"], ".2e") + " " + interval(floor["rel_bias2_ci"], ".2e"),
            num(curve["efficiency"], ".3g"),
        ))
    fits = table(["curve", "relMSE slope vs time [95 %]", "relMSE slope vs spp [95 %]",
                  "bias floor (rel. bias², top level) [95 %]", "efficiency 1/(rel. var × s)"],
                 rows)
    one = [(esc(side), esc(k.removesuffix("_s").replace("_", " ")), num(ref, ".3f", 1, " s"))
           for side, costs in c["one_time"].items() for k, ref in costs.items()]
    ref = c["reference"]
    render_settings = c["settings"]["render"]
    reps = [(num(p["spp"], "d"), num(p["replicates"], "d")) for p in raw["points"]]
    measured = (f'Measured at {num(render_settings["width"], "d")} × '
                f'{num(render_settings["height"], "d")} pixels; replicates per point (spp: K) '
                + ", ".join(f"{a}: {b}" for a, b in reps) + "; each point from its own "
                "independent replicates. ")
    noise = ("Where a curve's time barely grows with its spp (a render call's fixed cost is "
             "most of a small view's time: Mitsuba's at the quick size), its slope against time "
             "is not a convergence rate; the slope against spp is. ")
    if ref.value.get("relmse") is not None:
        noise = (f"The reference's own relMSE is {num(ref['relmse'], '.2e')} (grey band): a "
                 "point well above it measures the renderer, not the reference. ")
    return ("<h2>Error against run time</h2>"
            f'<div class="row">{render(p1)}{render(p2)}</div>'
            "<h3>Fitted slopes, bias floors, efficiency</h3>" + fits
            + '<p class="note">relMSE: mean over pixels of (X − R)² / (R² + 0.01) per replicate, '
              "minus the reference's own variance; error bars are ± one standard error over the "
              "replicates. The bias floor is the relMSE minus the replicate variance estimate: "
              "0 within its interval for an unbiased renderer, a positive constant that a "
              "biased one's curve flattens at (OIDN's is expected to be positive). Reference: "
              f"Mitsuba {num(ref['replicates'], 'd')} × {num(ref['spp'], 'd')} spp. "
              + measured + noise + "</p>"
            + f'<div class="row">{render(p3)}<div><h3>One-time costs (not in the time axis)</h3>'
            + table(["side", "cost", "seconds"], one, numeric=(2,)) + "</div></div>"
            + source(CONVERGE))


def _images(data: ReportData, files: dict[str, str]) -> dict[str, np.ndarray | None]:
    return {k: data.exr(f"{CONVERGE_DIR}/{f}") for k, f in files.items()}


def equal_time_section(data: ReportData, c: Ref | None) -> str:
    if c is None or not c.value["equal_time"]:
        return ""
    out = ["<h2>Equal-time comparison</h2>",
           '<p class="note">Each row gives both renderers the same sampling time. Drag the '
           "slider to reveal the Vulkan image over Mitsuba's; hover to see Mitsuba's alone. "
           "Relative error |L − L<sub>ref</sub>| / (L<sub>ref</sub> + 0.01) and FLIP (HDR) are "
           "against the reference; all computed from the EXRs named below.</p>"]
    for et in c["equal_time"]:
        e = et.value
        imgs = _images(data, {"vulkan": e["vulkan"]["file"], "mitsuba": e["mitsuba"]["file"],
                              "vulkan_denoised": e["vulkan_denoised"]["file"],
                              "reference": e["reference"]})
        ref = imgs["reference"]
        if any(v is None for v in imgs.values()):
            out.append("<p>Equal-time images missing.</p>")
            continue
        u_v = im.png_uri(im.tonemap_to_srgb8(imgs["vulkan"]))
        u_m = im.png_uri(im.tonemap_to_srgb8(imgs["mitsuba"]))
        swap = (f'<figure><div class="cmp">{im.img(u_m, "Mitsuba", "base")}'
                f'{im.img(u_v, "Vulkan", "over")}<input type="range" min="0" max="100" '
                "value=\"50\" oninput=\"this.parentNode.querySelector('.over').style.clipPath="
                "'inset(0 '+(100-this.value)+'% 0 0)'\"></div><figcaption>left: Vulkan "
                f'{num(et["vulkan"]["spp"], "d")} spp, right: Mitsuba '
                f'{num(et["mitsuba"]["spp"], "d")} spp</figcaption></figure>')
        cells = [swap]
        for key, label in (("vulkan", "Vulkan"), ("vulkan_denoised", "Vulkan + OIDN"),
                           ("mitsuba", "Mitsuba")):
            rel = im.relative_error(imgs[key], ref)
            flip, mean_flip = im.flip_map(imgs[key], ref)
            cells.append(
                f'<figure>{im.img(im.png_uri(im.colormap(rel)), label + " relative error")}'
                f'{im.colorbar("0", "≥ 1", label="relative error")}'
                f'{im.img(im.png_uri(flip), label + " FLIP")}'
                f'{im.colorbar("0", "1", label="FLIP")}<figcaption>{esc(label)}: mean relative '
                f'error {fmt(float(np.mean(rel)))}, mean FLIP {fmt(mean_flip)}</figcaption>'
                "</figure>")
        cells.append(f'<figure>{im.preview(ref, "reference")}<figcaption>reference '
                     "(Mitsuba, high spp)</figcaption></figure>")
        out.append(f'<h3>budget {num(et["budget_s"], ".3f", 1, " s")}</h3>'
                   f'<div class="row">{"".join(cells)}</div>'
                   + source(*(f"{CONVERGE_DIR}/{e[k]['file']}" for k in
                              ("vulkan", "vulkan_denoised", "mitsuba")),
                            f"{CONVERGE_DIR}/{e['reference']}"))
    return "\n".join(out)


def maps_section(data: ReportData, name: str) -> str:
    files = {t: f"{MAPS_DIR}/{name}_{t}.exr" for t in ("vulkan", "mitsuba", "z", "q")}
    imgs = {t: data.exr(f) for t, f in files.items()}
    if any(v is None for v in imgs.values()):
        return ""
    z = np.nanmean(imgs["z"], axis=-1)
    q = np.nanmin(imgs["q"], axis=-1)
    z_rgb = im.colormap((z / Z_RANGE + 1) / 2, im.DIVERGING)
    q_rgb = im.colormap(-np.log10(np.maximum(q, 1e-300)) / Q_DECADES)
    figs = [
        f'<figure>{im.preview(imgs["vulkan"], "Vulkan mean")}<figcaption>Vulkan, mean of the '
        "validate replicates</figcaption></figure>",
        f'<figure>{im.preview(imgs["mitsuba"], "Mitsuba mean")}<figcaption>Mitsuba, mean of '
        "the validate replicates</figcaption></figure>",
        f'<figure>{im.img(im.png_uri(z_rgb), "z map")}'
        f'{im.colorbar(f"−{Z_RANGE:g}", f"+{Z_RANGE:g}", im.DIVERGING, "Welch t")}'
        "<figcaption>per-pixel Welch t (channel mean): red where Vulkan is brighter. "
        "Noise is salt and pepper; a bias is a shape.</figcaption></figure>",
        f'<figure>{im.img(im.png_uri(q_rgb), "q map")}'
        f'{im.colorbar("q = 1", f"q = 1e-{Q_DECADES:g}", label="−log10 q")}'
        "<figcaption>Benjamini–Hochberg q per pixel (smallest channel)</figcaption></figure>",
    ]
    return ("<h2>Where Vulkan and Mitsuba differ (vpt validate)</h2>"
            f'<div class="row">{"".join(figs)}</div>' + source(*files.values()))


def clamp_section(c: Ref | None) -> str:
    if c is None or not c.value["clamp"]:
        return ""
    pts = [p for p in c["clamp"] if p.value["threshold"] > 0]
    off = next((p for p in c["clamp"] if p.value["threshold"] == 0), None)
    x = [p.value["threshold"] for p in pts]
    y = [100 * p.value["rel_bias"] for p in pts]
    err = [100 * (p.value["rel_bias_ci"][1] - p.value["rel_bias_ci"][0]) / 2 for p in pts]
    bands = []
    if off is not None:
        lo, hi = off.value["rel_bias_ci"]
        bands.append(Band(100 * lo, 100 * hi, PALETTE["mitsuba"],
                          "clamp off: 95 % interval of the bias"))
    plot = Plot("clamp threshold (max channel of a sample)", "relative bias of mean luminance, %",
                "Firefly clamp: bias against threshold", ylog=False,
                series=[Series("clamp on", x, y, err, PALETTE["vulkan"])], bands=bands, hline=0.0)
    rows = [(num(p["threshold"], "g") if p.value["threshold"] else "off",
             num(p["rel_bias"], "+.2f", 100, " %") + " " + interval(p["rel_bias_ci"], "+.2f", 100),
             num(p["point"]["rel_bias2"], ".2e"), num(p["point"]["relmse"], ".3g"))
            for p in c["clamp"]]
    return ("<h2>Firefly clamp</h2>"
            f'<div class="row">{render(plot)}<div>'
            + table(["threshold", "relative bias [95 %]", "bias floor (rel. bias²)", "relMSE"],
                    rows, numeric=(1, 2, 3))
            + '<p class="note">The clamp scales a sample whose largest channel exceeds the '
              "threshold down to it: energy is lost, so the bias is negative and shrinks as the "
              "threshold grows. Validation runs with the clamp off.</p></div></div>"
            + source(CONVERGE))


def sampler_section(c: Ref | None) -> str:
    if c is None:
        return ""
    curves = c["curves"]
    plot = Plot("samples per pixel", "relMSE", "Sampler: Sobol + blue noise against PCG",
                series=[_series(curves[k], k, "spp", "relmse", "relmse_se")
                        for k in ("vulkan", "vulkan_pcg")],
                guides=_guide(curves["vulkan_pcg"], "spp", "relmse", -1.0, "slope −1"))
    rows = []
    for k in ("vulkan", "vulkan_pcg"):
        fit = curves[k].get("fit_relmse_spp")
        rows.append((esc(LABELS[k]), (num(fit["slope"], "+.2f") + " "
                                      + interval(fit["slope_ci"], "+.2f"))
                     if fit and fit.value else "–",
                     num(curves[k]["points"][-1]["relmse"], ".3g")))
    return ("<h2>Sampler</h2>"
            f'<div class="row">{render(plot)}<div>'
            + table(["sampler", "relMSE slope vs spp [95 %]", "relMSE at the top level"], rows)
            + '<p class="note">Randomised QMC can converge faster than −1 where the integrand is '
              "smooth; both must stay unbiased.</p></div></div>" + source(CONVERGE))


def scene_page(data: ReportData, name: str) -> str:
    v = data.scene(data.validate, name)
    c = data.scene(data.converge, name)
    passed = v.value["passed"] if v is not None else None
    body = (f'<p><a href="index.html">← all scenes</a></p><h1>{esc(name)} {badge(passed)}</h1>'
            + verdict_section(v) + convergence_section(c) + equal_time_section(data, c)
            + maps_section(data, name) + clamp_section(c) + sampler_section(c))
    return page(f"vpt report: {name}", body)
