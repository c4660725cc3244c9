"""`vpt report --quick` as `make run` runs it (the quick scene set) and `vpt converge`: the
pages are built from the files alone (every number on them matches the JSON it names), embed
everything (no URL leaves a page, checked statically and by Chromium's Content-Security-Policy
reports), every image decodes, a screenshot is not blank; every section of the full record is
there; the quick curves are readable (replicates per point, a reference far below every error);
the convergence figures show the biases they must (the firefly clamp, OIDN); a report on a
mutant shader directory shows the scene failing."""

from __future__ import annotations

import base64
import io
import json
import re
import shutil
import subprocess
from html import escape as html_escape
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from oracle.catalogues.vpt_images import IMAGE_MUTATIONS
from oracle.catalogues.vpt_shaders import mutated_shader_dir
from oracle.cli.main import main
from oracle.cli.report_steps import CHI2_SHOWN, QUICK, QUICK_STRESS, STEPS
from oracle.report.data import resolve
from oracle.report.html import fmt
from oracle.verdicts.convergence.converge import ConvergeConfig
from tests.helpers.paths import SCENES

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")


@pytest.fixture(scope="module")
def report(tmp_path_factory, verdict_reference_cache) -> Path:
    """One quick report as `make run` writes it, every step but the (slow) defect catalogue."""
    out = tmp_path_factory.mktemp("report")
    cache = verdict_reference_cache
    mp = pytest.MonkeyPatch()
    mp.setenv("VPT_CACHE_DIR", str(cache))
    try:
        code = main(["report", "--quick", "-o", str(out)])
    finally:
        mp.undo()
    assert code == 0
    return out


class _Collect(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.numbers: list[tuple[dict[str, str], str]] = []
        self.urls: list[tuple[str, str, str]] = []  # (tag, attribute, value)
        self._open: dict[str, str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        for key in ("src", "href", "xlink:href", "action", "poster", "data"):
            if key in a:
                self.urls.append((tag, key, a[key]))
        if "data-src" in a:
            self._open = a

    def handle_data(self, data: str) -> None:
        if self._open is not None:
            self.numbers.append((self._open, data))
            self._open = None


def _parse(page: Path) -> _Collect:
    c = _Collect()
    c.feed(page.read_text())
    return c


def _pages(report: Path) -> list[Path]:
    return [report / "index.html", *sorted(p for p in report.glob("*.html")
                                           if p.name != "index.html")]


def test_every_number_on_the_pages_matches_its_json(report):
    checked = 0
    for page in _pages(report):
        for attrs, shown in _parse(page).numbers:
            value = resolve(report, attrs["data-src"])
            assert repr(value) == attrs["data-value"], (page.name, attrs)
            scale = float(attrs["data-scale"])
            expected = fmt(value * scale if scale != 1.0 else value, attrs["data-format"])
            assert shown.startswith(expected), (page.name, attrs["data-src"], shown, expected)
            checked += 1
    assert checked > 100  # the verdict, slopes, floors, calibration, chi2 and provenance


def test_verdict_on_the_page_is_the_validate_json(report):
    v = json.loads((report / "validate.json").read_text())["scenes"][0]
    html = (report / f'{v["name"]}.html').read_text()
    assert ('data-src="validate.json#/scenes/0/verdict/p_value" '
            f'data-value="{v["verdict"]["p_value"]!r}"') in html
    assert ("PASS" if v["passed"] else "FAIL") in html.split("</h1>")[0]


def test_pages_reference_nothing_outside_themselves(report):
    names = {p.name for p in _pages(report)}
    for page in _pages(report):
        text = page.read_text()
        for tag, key, value in _parse(page).urls:
            ok = value.startswith("data:") if key == "src" else value in names
            assert ok, (page.name, tag, key, value[:80])
        assert not re.search(r"(?i)\b(https?|ftp|wss?):", text), page.name
        assert not re.search(r"url\((?!#)", text), page.name  # CSS url() only to ids
        assert "@import" not in text


def test_every_embedded_image_decodes(report):
    for page in _pages(report):
        uris = [v for tag, key, v in _parse(page).urls if tag == "img" and key == "src"]
        for uri in uris:
            head, _, payload = uri.partition(",")
            assert head == "data:image/png;base64", head
            with Image.open(io.BytesIO(base64.b64decode(payload, validate=True))) as im:
                im.load()  # the whole stream, not just the header
                assert im.size[0] > 0 and im.size[1] > 0
        assert page.name == "index.html" or len(uris) >= 10


def test_index_shows_the_quick_chi2_grid_and_the_kept_tables(report):
    records = json.loads((report / "chi2.json").read_text())
    html = (report / "index.html").read_text()
    # the quick subset: both single lobes whole, the combined lobe of the orange dielectric
    assert len(records) == 65
    assert {r["key"].split(",")[0] for r in records} == {"diffuse", "specular", "combined"}
    assert all(r["key"].endswith("m=0,orange") for r in records if r["key"].startswith("comb"))
    assert "this run covers 65 of its 185 points" in html
    grid = html.split("Observed against expected")[0]
    for i in range(len(records)):  # every point has its cell in the p-value grids
        assert f'data-src="chi2.json#/{i}/p_value"' in grid, records[i]["key"]
    kept = [r for r in records if r["dump"]]
    assert {r["key"] for r in kept} >= set(CHI2_SHOWN)
    tables = html.split("Observed against expected")[1].split("MIS weights")[0]
    assert tables.count("<img") == 3 * len(kept)  # observed, expected, residual per point


def test_index_shows_the_mis_and_alias_table_checks(report):
    checks = json.loads((report / "checks.json").read_text())["checks"]
    html = (report / "index.html").read_text()
    section = html.split("<h2>MIS weights and environment sampling")[1].split("<h2>")[0]
    assert {c["name"] for c in checks} >= {"mis_weights_sum", "alias_pmf", "env_chi2_texel"}
    for i in range(len(checks)):
        assert f'data-src="checks.json#/checks/{i}/worst"' in section


def test_index_shows_the_stiff_case_table(report):
    stress = json.loads((report / "stress.json").read_text())
    html = (report / "index.html").read_text()
    section = html.split("<h2>Stiff and extreme cases")[1].split("<h2>")[0]
    assert stress["only"] == list(QUICK_STRESS)
    assert [c["name"] for c in stress["cases"]] == list(QUICK_STRESS)
    assert html_escape(f"the {len(QUICK_STRESS)} chosen of the battery's "
                       f"{stress['battery_cases']} cases") in section
    for i, case in enumerate(stress["cases"]):
        assert case["name"] in section
        assert f'data-src="stress.json#/cases/{i}/nan"' in section


def test_the_quick_report_has_every_section(report):
    """`make run`'s report: every section of the full record, each saying it is the quick
    subset where it is one."""
    index = (report / "index.html").read_text()
    # the defect catalogue is opt-in at both sizes (--with-mutants); nothing else is missing
    assert json.loads((report / "provenance.json").read_text())["settings"]["commands"].keys() \
        == set(STEPS) - {"mutants"}
    assert "Not in this report: <code>mutants.json</code>." in index
    for title in ("Size of this report: quick", "Scenes", "Calibration (A/A)",
                  "BRDF sampling: chi-square grid", "MIS weights and environment sampling",
                  "Stiff and extreme cases", "Provenance"):
        assert f"<h2>{title}" in index, title
    assert "This is the quick subset" in index
    steps = json.loads((report / "provenance.json").read_text())["settings"]
    assert steps["size"]["name"] == "quick"
    assert [s["step"] for s in steps["size"]["steps"]] == list(STEPS)
    for step in ("validate", "converge", "calibrate", "chi2", "checks", "stress"):
        t = steps["step_seconds"][step]
        assert t["wall_s"] > 0 and t["cpu_s"] > 0, step
        assert f'data-src="provenance.json#/settings/step_seconds/{step}/wall_s"' in index
    page = (report / f"{QUICK.scenes[0]}.html").read_text()
    for title in ("Verdict", "Error against run time", "Equal-time comparison",
                  "Where Vulkan and Mitsuba differ (vpt validate)", "Firefly clamp", "Sampler"):
        assert f"<h2>{title}" in page, title
    assert "Not measured" not in page and "Not validated" not in page


def test_quick_curves_are_readable(report):
    """Independent replicates per point, more where a replicate is heavy-tailed (low spp), and
    a reference whose own noise is far below every error plotted."""
    c = json.loads((report / "converge" / "converge.json").read_text())["scenes"][0]
    config = ConvergeConfig.quick()
    ref = c["reference"]
    assert ref["replicates"] * ref["spp"] >= 128 * config.levels[-1]
    smallest = min(p["relmse"] for curve in c["curves"].values() for p in curve["points"]
                   if p["relmse"] is not None and p["relmse"] > 0)
    assert ref["relmse"] < smallest / 10, (ref["relmse"], smallest)
    for curve in c["curves"].values():
        for p in curve["points"]:
            assert p["replicates"] == config.replicates_at(p["spp"]) >= 16
            assert p["replicates"] * p["spp"] >= config.level_samples
    assert html_escape("the reference's own relMSE") in (
        report / f"{QUICK.scenes[0]}.html").read_text()


def test_converge_json_shows_the_biases_it_must(report):
    c = json.loads((report / "converge" / "converge.json").read_text())["scenes"][0]
    raw, den = c["curves"]["vulkan"], c["curves"]["vulkan_denoised"]
    assert [p["spp"] for p in raw["points"]] == [1, 2, 4, 8, 16, 32]
    assert raw["fit_relmse_time"]["slope"] < 0 and raw["fit_relmse_spp"]["slope"] < 0
    # OIDN smooths, so its floor is positive; a clamp at 0.5 under a sun of radiance 6 loses
    # energy.
    assert den["bias_floor"]["rel_bias2_ci"][0] > 0
    clamp = {p["threshold"]: p for p in c["clamp"]}
    assert clamp[0.5]["rel_bias_ci"][1] < 0 and clamp[0.0]["rel_bias_ci"][0] < 0
    assert clamp[0.5]["rel_bias"] < clamp[32.0]["rel_bias"]
    for et in c["equal_time"]:
        assert et["mitsuba"]["spp"] >= 1
        assert (report / "converge" / et["vulkan"]["file"]).is_file()
    assert set(c["one_time"]) == {"vulkan", "mitsuba", "oidn"}


def test_a_second_run_reuses_the_files(report, capsys):
    code = main(["report", "--quick", "-o", str(report)])
    out = capsys.readouterr().out
    assert code == 0 and out.count("is up to date") == 6


def _chromium(*args: str, tmp: Path) -> subprocess.CompletedProcess:
    profile = tmp / f"profile-{len(list(tmp.glob('profile-*')))}"
    profile.mkdir()
    return subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", f"--user-data-dir={profile}", *args],
        capture_output=True, text=True, timeout=120, check=False)


@needs_chromium
def test_pages_open_in_chromium_images_decode_and_no_request_leaves(report, tmp_path):
    for page in _pages(report):
        r = _chromium("--virtual-time-budget=5000", "--dump-dom", page.as_uri(), tmp=tmp_path)
        body = re.search(r"<body([^>]*)>", r.stdout)
        assert body, (page.name, r.stderr[-500:])
        attrs = dict(re.findall(r'data-([a-z-]+)="([^"]*)"', body.group(1)))
        assert attrs.get("ready") == "1", (page.name, attrs)
        assert attrs["violations"] == "0", (page.name, attrs.get("blocked"))
        assert attrs["images"] == attrs["images-decoded"], (page.name, attrs)
        if page.name != "index.html":
            assert int(attrs["images"]) >= 10  # previews, error and FLIP maps, z and q maps


@needs_chromium
def test_screenshot_of_a_scene_page_is_not_blank(report, tmp_path):
    shot = tmp_path / "shot.png"
    _chromium(f"--screenshot={shot}", "--window-size=1200,1800",
              (report / f"{QUICK.scenes[0]}.html").as_uri(), tmp=tmp_path)
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=np.float64)
    assert pixels.shape[:2] == (1800, 1200)
    assert pixels.std() > 20 and len(np.unique(pixels.reshape(-1, 3), axis=0)) > 500


@pytest.mark.verdict
def test_report_on_a_mutant_shader_directory_shows_the_scene_failing(tmp_path, monkeypatch,
                                                                     verdict_reference_cache):
    monkeypatch.setenv("VPT_CACHE_DIR", str(verdict_reference_cache))
    mutant = next(m for m in IMAGE_MUTATIONS if m.name == "roughness_from_blue")
    with mutated_shader_dir(mutant) as shader_dir:
        code = main(["report", str(SCENES / "default.json"), "--quick", "--steps", "validate",
                     "--shader-dir", str(shader_dir), "-o", str(tmp_path / "out")])
    assert code == 0
    v = json.loads((tmp_path / "out" / "validate.json").read_text())
    assert not v["scenes"][0]["passed"]
    index = (tmp_path / "out" / "index.html").read_text()
    row = next(r for r in index.split("<tr>") if 'href="default.html"' in r)
    assert "badge fail" in row and "badge pass" not in row
    page = (tmp_path / "out" / "default.html").read_text()
    assert '<span class="badge fail">FAIL</span>' in page.split("</h1>")[0]


@pytest.mark.parametrize("command", ["report", "converge"])
def test_help(command, capsys):
    with pytest.raises(SystemExit) as e:
        main([command, "--help"])
    assert e.value.code == 0 and "--quick" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["report", "converge"])
def test_a_broken_scene_is_one_line_and_nothing_written(command, tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "bad", "gltf": "missing.gltf"}')
    out = tmp_path / "out"
    assert main([command, str(bad), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "missing.gltf" in err
    assert not out.exists()


def test_an_unknown_step_is_bad_input(tmp_path, capsys):
    assert main(["report", "--steps", "validate,render", "-o", str(tmp_path / "o")]) == 2
    assert "render" in capsys.readouterr().err
