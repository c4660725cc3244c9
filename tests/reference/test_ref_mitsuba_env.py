"""init_mitsuba in fresh interpreters: the LLVM library path, the variant, the fallback."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from reference.mitsuba_env import LIBLLVM_19
from tests.helpers.paths import REPO


def run(code: str, env_drop: tuple[str, ...] = ()) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in env_drop}
    env["PYTHONPATH"] = str(REPO)
    return subprocess.run(
        [sys.executable, "-W", "always", "-c", code],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=True,
    )


@pytest.mark.skipif(not LIBLLVM_19.exists(), reason="needs LLVM 19")
def test_sets_libllvm_and_picks_llvm():
    out = run(
        "import os; from reference.mitsuba_env import init_mitsuba; v = init_mitsuba(); "
        "print(v, os.environ['DRJIT_LIBLLVM_PATH'])",
        env_drop=("DRJIT_LIBLLVM_PATH",),
    )
    assert out.stdout.split() == ["llvm_ad_rgb", str(LIBLLVM_19)]


def test_unavailable_variant_falls_back_to_scalar_with_a_warning():
    out = run("from reference.mitsuba_env import init_mitsuba; print(init_mitsuba('no_such'))")
    assert out.stdout.strip() == "scalar_rgb"
    assert "falling back" in out.stderr


def test_the_variant_can_be_chosen_for_the_whole_process():
    """$VPT_MITSUBA_VARIANT picks the variant before the plugins register (cuda_ad_rgb on an
    NVIDIA machine); the plugins then bind to it."""
    code = ("import os; os.environ['VPT_MITSUBA_VARIANT'] = 'scalar_rgb'; "
            "import reference.gltf_bsdf, mitsuba as mi; print(mi.variant())")
    assert run(code).stdout.strip() == "scalar_rgb"


def test_a_variant_that_is_not_rgb_is_refused_by_name():
    code = ("import os; os.environ['VPT_MITSUBA_VARIANT'] = 'scalar_spectral'\n"
            "from reference.mitsuba_env import init_mitsuba\n"
            "try:\n    init_mitsuba()\nexcept Exception as e:\n    print(type(e).__name__, e)")
    out = run(code).stdout
    assert out.startswith("InputError") and "scalar_spectral" in out and "RGB" in out
