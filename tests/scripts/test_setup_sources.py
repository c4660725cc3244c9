"""Set-up: the apt-source reading and the step reporting of scripts/bootstrap.sh, without root.

CI's machine already has every package, so the branches that install them never run there; these
tests run the same shell functions over fake apt directories instead.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from tests.helpers.paths import REPO, SCRIPTS

DEB822_DEBIAN12 = """\
Types: deb
# http://snapshot.example/archive/debian/20250520T000000Z
URIs: http://mirror.example/debian
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: http://mirror.example/debian-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
"""

ONE_LINE = """\
# the classic format
deb-src http://src.example/debian bookworm main
deb [arch=amd64 signed-by=/k.gpg] http://oneline.example/debian/ bookworm main
deb http://oneline.example/debian-security bookworm-security main
"""


def _bash(script: str, apt_dir: Path, **env: str) -> subprocess.CompletedProcess:
    body = f'source "{SCRIPTS}/apt_sources.sh"; source "{SCRIPTS}/steps.sh"; {script}'
    return subprocess.run(
        ["bash", "-c", body, "_", str(apt_dir)],
        capture_output=True,
        text=True,
        env={"PATH": "/usr/bin:/bin", **env},
        timeout=30,
    )


def _apt_dir(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "apt"
    (root / "sources.list.d").mkdir(parents=True)
    for name, text in files.items():
        (root / name).write_text(text)
    return root


def test_deb822_only_without_sources_list(tmp_path):
    apt = _apt_dir(tmp_path, {"sources.list.d/debian.sources": DEB822_DEBIAN12})
    assert not (apt / "sources.list").exists()
    r = _bash('vpt_debian_mirror "$1"', apt)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "http://mirror.example/debian"
    r = _bash('vpt_backports_entry "$1"', apt)
    assert r.stdout.strip() == "deb http://mirror.example/debian bookworm-backports main"


def test_one_line_format_with_options_and_trailing_slash(tmp_path):
    apt = _apt_dir(tmp_path, {"sources.list": ONE_LINE})
    r = _bash('vpt_debian_mirror "$1"', apt)
    assert r.stdout.strip() == "http://oneline.example/debian"


def test_entries_list_both_formats_and_skip_source_and_disabled(tmp_path):
    disabled = "Types: deb\nURIs: http://off.example/debian\nSuites: bookworm\nEnabled: no\n"
    apt = _apt_dir(
        tmp_path,
        {
            "sources.list": ONE_LINE,
            "sources.list.d/debian.sources": DEB822_DEBIAN12,
            "sources.list.d/off.sources": disabled,
            "sources.list.d/other.list.disabled-by-farm": "deb http://ignored.example/ x main\n",
        },
    )
    r = _bash('vpt_apt_entries "$1"', apt)
    entries = [tuple(line.split()) for line in r.stdout.splitlines()]
    assert ("http://oneline.example/debian/", "bookworm") in entries
    assert ("http://mirror.example/debian", "bookworm-updates") in entries
    assert all("src.example" not in u and "off.example" not in u for u, _ in entries)
    assert all("ignored.example" not in u for u, _ in entries)
    # sources.list comes first, as apt reads it.
    assert entries[0] == ("http://oneline.example/debian/", "bookworm")


def test_deb822_continuation_lines_and_several_uris(tmp_path):
    text = (
        "Types: deb\nURIs:\n http://a.example/debian\n http://b.example/debian\n"
        "Suites: bookworm\n"
    )
    apt = _apt_dir(tmp_path, {"sources.list.d/multi.sources": text})
    r = _bash('vpt_apt_entries "$1"', apt)
    assert r.stdout.split("\n")[:2] == [
        "http://a.example/debian bookworm",
        "http://b.example/debian bookworm",
    ]


@pytest.mark.parametrize(
    "files",
    [
        {"sources.list.d/bp.list": "deb http://m.example/debian bookworm-backports main\n"},
        {
            "sources.list.d/debian.sources": DEB822_DEBIAN12.replace(
                "bookworm bookworm-updates", "bookworm bookworm-updates bookworm-backports"
            )
        },
    ],
    ids=["one-line", "deb822"],
)
def test_machine_that_already_has_backports(tmp_path, files):
    apt = _apt_dir(tmp_path, files)
    assert _bash('vpt_has_backports "$1"', apt).returncode == 0


def test_machine_without_backports(tmp_path):
    apt = _apt_dir(tmp_path, {"sources.list.d/debian.sources": DEB822_DEBIAN12})
    assert _bash('vpt_has_backports "$1"', apt).returncode == 1


@pytest.mark.parametrize(
    "files",
    [{}, {"sources.list.d/sec.sources": DEB822_DEBIAN12.split("\n\n")[1]}],
    ids=["no-sources-at-all", "security-only"],
)
def test_no_mirror_says_what_was_looked_for_and_how_to_fix(tmp_path, files):
    apt = _apt_dir(tmp_path, files)
    r = _bash('vpt_backports_entry "$1"', apt)
    assert r.returncode == 1
    assert r.stdout == ""
    msg = r.stderr.strip()
    assert len(msg.splitlines()) == 1
    assert "no Debian mirror" in msg and "URIs:" in msg and "sources.list" in msg
    assert "bookworm-backports main" in msg  # how to add it by hand


def test_failed_step_prints_one_line_naming_step_and_cause(tmp_path):
    r = _bash(
        "step 'install things' sh -c 'echo progress; echo E: Unable to locate package x >&2; "
        "exit 100'",
        tmp_path,
        VPT_LOG_DIR=str(tmp_path / "logs"),
    )
    assert r.returncode == 1
    err = r.stderr.strip().splitlines()
    assert len(err) == 1
    assert "step 'install things' failed (exit 100)" in err[0]
    assert "E: Unable to locate package x" in err[0]
    log = err[0].split("full log: ")[1].rstrip(")")
    assert "progress" in Path(log).read_text()


def test_successful_step_only_announces_itself(tmp_path):
    r = _bash("step 'quiet' sh -c 'echo noise'; echo after", tmp_path,
              VPT_LOG_DIR=str(tmp_path / "logs"))
    assert r.returncode == 0
    assert r.stdout.splitlines() == ["bootstrap: quiet", "after"]


def test_second_bootstrap_run_installs_nothing():
    """On a machine that is set up (CI's, and this one after `make`), bootstrap does no step."""
    venv = REPO / ".venv"
    if not (venv / "bin" / "python").exists():
        pytest.skip("no .venv: the project was not set up by the Makefile")
    r = subprocess.run(
        ["bash", str(SCRIPTS / "bootstrap.sh")], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout == "", f"a set-up machine ran steps: {r.stdout}"
