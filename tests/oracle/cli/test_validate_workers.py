"""`vpt validate --workers 2` (a local Dask cluster) gives the verdict of `vpt validate` bit for
bit: the same seeds, p-values, looks and figures in the JSON, only timings and worker names
differing. And the executor options' bad input: one line, exit 2, before anything renders."""

from __future__ import annotations

import json

import pytest

from oracle.cli.main import main
from tests.helpers.executor import small_manifest

# provenance: when and by which command line each run was made
TIMING = {"seconds", "ms_per_frame", "rays_per_second", "paths_per_second", "workers", "provenance"}


def _without_timings(x):
    """The JSON less what may differ between two identical runs: seconds and worker names."""
    if isinstance(x, dict):
        return {k: _without_timings(v) for k, v in x.items() if k not in TIMING}
    if isinstance(x, list):
        return [_without_timings(v) for v in x]
    return x


def test_validate_with_two_workers_gives_the_same_json(tmp_path, capsys):
    scene = small_manifest(tmp_path)
    out = {}
    for tag, extra in (("here", []), ("workers", ["--workers", "2"])):
        js = tmp_path / f"{tag}.json"
        code = main(["validate", str(scene), "--no-cache", "--json", str(js), *extra])
        assert code == 0, capsys.readouterr()
        out[tag] = json.loads(js.read_text())
    here, there = out["here"], out["workers"]
    assert here["scenes"][0]["verdict"]["p_value"] == there["scenes"][0]["verdict"]["p_value"]
    assert (here["scenes"][0]["sequential"]["looks"]
            == there["scenes"][0]["sequential"]["looks"])
    assert _without_timings(here) == _without_timings(there)
    # the replicates did render on two other processes
    workers = there["scenes"][0]["vulkan"]["info"]["workers"]
    assert len(workers) == 2 and workers != here["scenes"][0]["vulkan"]["info"]["workers"]


@pytest.mark.parametrize("args, message", [
    (["--workers", "0"], "--workers 0: must be in [1, 256]"),
    (["--cluster", "no-port-here"], "not a scheduler address"),
    (["--cluster", "tcp://127.0.0.1:1", "--workers", "2"], "not allowed with argument"),
])
def test_executor_options_bad_input_is_one_line_and_exit_2(args, message, capsys):
    with pytest.raises(SystemExit) as info:
        code = main(["validate", *args])
        raise SystemExit(code)
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_an_unreachable_scheduler_is_bad_input(tmp_path, capsys):
    # port 1 on loopback: nothing listens there
    code = main(["validate", str(small_manifest(tmp_path)), "--cluster", "tcp://127.0.0.1:1"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "cannot reach the Dask scheduler" in err and len(err.splitlines()) == 1
