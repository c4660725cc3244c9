"""`vpt checks` (the MIS and environment-sampling checks as one JSON file for the report) reaches
the CI tests' verdicts: every check passes on the built-in shaders and the checks a mutant names
fail on it; `vpt chi2 --keep-tables` keeps a passing point's tables."""

from __future__ import annotations

import json

import numpy as np
import pytest

from oracle.catalogues.vpt_shaders import MUTATIONS, mutated_shader_dir
from oracle.cli.main import main

SAMPLES = ["--env-samples", "200000"]  # a fifth of CI's: enough for the mutants below


def _run(tmp_path, *extra: str) -> tuple[int, dict]:
    out = tmp_path / "checks.json"
    code = main(["checks", *SAMPLES, "--json", str(out), *extra])
    return code, json.loads(out.read_text())


def test_every_check_passes_on_the_built_in_shaders(tmp_path):
    code, result = _run(tmp_path)
    names = {(c["group"], c["name"]) for c in result["checks"]}
    assert code == 0 and result["passed"]
    assert {("mis", "mis_weights_sum"), ("mis", "mis_nee_pdfs"), ("mis", "mis_continuation"),
            ("env", "alias_pmf"), ("env", "env_chi2_texel"), ("env", "env_chi2_direction"),
            ("env", "env_pdf_normalisation"), ("env", "env_pointwise")} <= names
    assert len(result["checks"]) == 4 + 5 * 5  # 4 MIS records, 5 checks on each of 5 maps


@pytest.mark.parametrize("name", ["miss_mis_swapped", "alias_coin_inverted",
                                  "env_pdf_no_sin_theta"])
def test_the_checks_a_mutant_names_fail_on_it(tmp_path, name):
    mutation = next(m for m in MUTATIONS if m.name == name)
    with mutated_shader_dir(mutation) as shaders:
        code, result = _run(tmp_path, "--shader-dir", str(shaders))
    failed = {c["name"] for c in result["checks"] if not c["passed"]}
    assert code == 1 and not result["passed"]
    assert failed & set(mutation.caught_by), (failed, mutation.caught_by)


def test_chi2_keeps_the_tables_of_a_passing_point(tmp_path):
    key = "specular,theta=60,r=0.5"
    out = tmp_path / "chi2.json"
    code = main(["chi2", "--lobe", "specular", "--roughness", "0.5", "--theta", "60",
                 "--samples", "100000", "--json", str(out), "--dump-dir", str(tmp_path / "t"),
                 "--keep-tables", key])
    (record,) = json.loads(out.read_text())
    assert code == 0 and record["passed"] and record["dump"]
    with np.load(tmp_path / "t" / "chi2_specular_theta60_r0.5.npz") as z:
        observed, expected = z["observed"], z["expected"]
    assert observed.shape == expected.shape == (40, 64)
    assert observed.sum() <= 100000 and abs(expected.sum() - observed.sum()) < 0.01 * 100000


def test_chi2_keep_tables_of_an_unknown_point_is_bad_input(tmp_path, capsys):
    code = main(["chi2", "--json", str(tmp_path / "c.json"), "--keep-tables", "specular,r=7"])
    assert code == 2 and "no grid point specular,r=7" in capsys.readouterr().err
    assert not (tmp_path / "c.json").exists()
