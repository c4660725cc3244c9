"""The product outside its checkout: the wheel (`pip wheel`, not editable) installed into a
fresh virtualenv in a temporary folder gives a `vpt` whose validate --shader-dir, mutants,
report and stress run from the installed package alone, with the checkout's verdicts.

Third-party packages come from this venv's site-packages through a .pth line (no download);
a .pth line adds a folder to sys.path without running the .pth files in it, so the editable
install's finder stays inactive there. The test proves that `oracle`, `scenes`, `reference` and
`vulkan_pt` (with its extension) import from the temporary venv's site-packages, runs every
command from a temporary working folder, and checks that nothing was written into
site-packages (caches go to $VPT_CACHE_DIR).

Cost (a 2-core CI machine): the wheel build reuses the editable install's CMake build folder;
validate runs one small scene (instances, --budget 0.2) with the battery's sampler group, the
cheapest that a catalogue mutant (unit_float_rounds_to_one, random.glsl) fails.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from dataclasses import dataclass
from pathlib import Path

import pytest

from oracle.catalogues.mutation import apply
from oracle.catalogues.vpt_shaders import BY_NAME
from oracle.verdicts.shader_battery import run_battery
from vpt_common.packages import PROJECT_PACKAGES

REPO = Path(__file__).resolve().parents[3]
SCENE = "instances.json"  # 48 x 48, 32 spp: one of the corpus's cheapest
BUDGET = "0.2"  # Vulkan seconds: enough for a verdict, little CI time
CHECKS = "sampler"  # the battery's cheapest group (~10 s)
MUTANT = "unit_float_rounds_to_one"  # caught by sampler_range
STRESS_CASE = "env_tiny_1x1_1x2"  # a Vulkan-only case of seconds


@dataclass
class Installed:
    root: Path
    wheel: Path
    site: Path  # the temporary venv's site-packages
    bin: Path
    cwd: Path  # an empty working folder outside the checkout
    cache: Path
    env: dict[str, str]

    def run(self, *args: str, timeout: float = 900) -> subprocess.CompletedProcess:
        return subprocess.run([str(self.bin / args[0]), *args[1:]], cwd=self.cwd, env=self.env,
                              capture_output=True, text=True, timeout=timeout)


def _files(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*") if p.is_file() and "__pycache__" not in p.parts}


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Installed:
    root = tmp_path_factory.mktemp("wheel")
    dist, venv = root / "dist", root / "venv"
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(REPO), "--no-deps",
                    "--no-build-isolation", "-q", "-w", str(dist)], check=True, cwd=root)
    (wheel,) = dist.glob("vpt_oracle-*.whl")
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q",
                    "--no-deps", "--no-index", str(wheel)], check=True, cwd=root)
    site = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()"
                                "['purelib'])"], capture_output=True, text=True, check=True,
                               cwd=root).stdout.strip())
    (site / "_vpt_test_third_party.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "PYTHONSAFEPATH")}
    env["VPT_CACHE_DIR"] = str(root / "cache")
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    (root / "cwd").mkdir()
    return Installed(root, wheel, site, venv / "bin", root / "cwd", root / "cache", env)


def test_the_wheel_ships_the_data_and_no_sources(installed):
    names = set(zipfile.ZipFile(installed.wheel).namelist())
    tops = {n.split("/")[0] for n in names}
    packages = set(PROJECT_PACKAGES)
    assert packages <= tops, f"package folders missing from the wheel: {packages - tops}"
    tracked = subprocess.run(["git", "ls-files", *PROJECT_PACKAGES], cwd=REPO, capture_output=True,
                             text=True).stdout.split()
    if not tracked:
        pytest.skip("not a git checkout: cannot list the tracked data files")
    data = {f for f in tracked if not f.endswith(".py") and not f.startswith("vulkan_pt/cpp/")}
    assert data and data <= names, sorted(data - names)[:10]
    assert not [n for n in names if n.startswith("vulkan_pt/cpp/")]
    assert any(n.startswith("vulkan_pt/_core") for n in names)


def test_the_package_imports_from_the_temporary_venv(installed):
    code = ("import json, sys, oracle, reference, scenes, vulkan_pt, vulkan_pt._core as core; "
            "print(json.dumps({'files': [m.__file__ for m in (oracle, reference, scenes, "
            "vulkan_pt, core)], 'editable': [m for m in sys.modules if 'editable' in m], "
            "'path': sys.path}))")
    r = installed.run("python", "-c", code)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)
    assert all(Path(f).resolve().is_relative_to(installed.site.resolve())
               for f in got["files"]), got["files"]
    assert got["editable"] == []
    assert str(REPO) not in got["path"]


def _validate(inst: Installed, shaders: Path, name: str) -> tuple[int, dict, str]:
    out = inst.root / f"{name}.json"
    r = inst.run("vpt", "validate", str(inst.site / "scenes" / SCENE), "--budget", BUDGET,
                 "--shader-dir", str(shaders), "--shader-checks", CHECKS, "--json", str(out))
    return r.returncode, json.loads(out.read_text()) if out.is_file() else {}, r.stdout + r.stderr


def _verdicts(checks) -> dict[str, bool]:
    return {c["name"]: c["passed"] for c in checks}


def _in_checkout(shaders: Path) -> dict[str, bool]:
    return {t.name: t.passed for t in run_battery(shaders, [CHECKS], progress=False)}


def test_validate_shader_dir_outside_the_checkout(installed, monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(installed.cache))  # the checkout's run, too
    before = _files(installed.site)
    clean = installed.root / "clean_shaders"
    shutil.copytree(installed.site / "vulkan_pt" / "shaders", clean)
    rc, report, log = _validate(installed, clean, "clean")
    assert rc == 0, log
    assert report["passed"] and all(s["passed"] for s in report["scenes"]), log
    assert _verdicts(report["shader_checks"]) == _in_checkout(clean)
    assert all(_verdicts(report["shader_checks"]).values())

    mutant = installed.root / "mutant_shaders"
    shutil.copytree(installed.site / "vulkan_pt" / "shaders", mutant)
    apply(BY_NAME[MUTANT], mutant)
    rc, report, log = _validate(installed, mutant, "mutant")
    assert rc == 1, log
    verdicts = _verdicts(report["shader_checks"])
    assert verdicts == _in_checkout(mutant)
    assert {n for n, ok in verdicts.items() if not ok} == {"sampler_range"}, log

    assert _files(installed.site) == before, "a command wrote into site-packages"
    assert any(installed.cache.rglob("*")), "nothing cached under $VPT_CACHE_DIR"


def test_the_other_commands_run_outside_the_checkout(installed):
    for args in (("vpt", "mutants", "--help"), ("vpt", "report", "--help"),
                 ("vpt", "stress", "--list")):
        r = installed.run(*args, timeout=120)
        assert r.returncode == 0, (args, r.stderr)
    assert STRESS_CASE in installed.run("vpt", "stress", "--list").stdout
    r = installed.run("vpt", "stress", "--only", STRESS_CASE, "--json",
                      str(installed.root / "stress.json"))
    assert r.returncode == 0, r.stdout + r.stderr
    (case,) = json.loads((installed.root / "stress.json").read_text())["cases"]
    assert case["passed"]
