"""The file engine's layout: replicates found by their (seed, spp) headers whatever their names,
counters carried through, and every file it cannot use refused with the file and the problem."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engines import files
from engines.contract import invalid_samples, request_seeds
from scenes.settings import RenderSettings
from vpt_common.errors import InputError
from vpt_common.exr import write_exr

SCENE = Path("/somewhere/corpus/toy_scene.json")  # only its stem names the folder
SETTINGS = RenderSettings(width=4, height=3, spp=8, seed=5)


def _write_request(root: Path, settings: RenderSettings, count: int, **header) -> list[np.ndarray]:
    rng = np.random.default_rng(1)
    images = []
    for k, seed in enumerate(request_seeds(settings, 0, count, files.SEED_STREAM)):
        image = rng.random((settings.height, settings.width, 3)).astype(np.float32)
        # names are free: reversed order, odd names
        files.write_replicate(root, SCENE, f"r{count - k}", image, seed, settings.spp,
                              seconds=0.5, counters={"nan_samples": k, "negative_samples": 1})
        images.append(image)
    return images


def test_replicates_come_back_by_seed_with_their_counters(tmp_path):
    images = _write_request(tmp_path, SETTINGS, 3)
    engine = files.FileEngine(tmp_path)
    assert engine.unsupported(SCENE, None) is None
    got = engine.render_range(SCENE, SETTINGS, 1, 3)
    assert got.seeds == request_seeds(SETTINGS, 1, 3, "vulkan")
    np.testing.assert_array_equal(got.images, np.stack(images[1:]))
    assert got.seconds == [0.5, 0.5]
    assert invalid_samples(got.counters).as_dict() == {"nan": 3, "inf": 0, "negative": 2}


def test_a_scene_without_a_folder_is_skipped_with_the_reason(tmp_path):
    reason = files.FileEngine(tmp_path).unsupported(SCENE, None)
    assert "toy_scene" in reason and "no folder" in reason


def test_a_request_the_folder_cannot_serve_names_seed_and_spp(tmp_path):
    _write_request(tmp_path, SETTINGS, 2)
    engine = files.FileEngine(tmp_path)
    with pytest.raises(InputError, match=r"vpt_seed=\d+ and vpt_spp=8 \(replicate 2"):
        engine.render_range(SCENE, SETTINGS, 0, 3)
    other_spp = RenderSettings(width=4, height=3, spp=16, seed=5)
    with pytest.raises(InputError, match="vpt_spp=16"):
        engine.render_range(SCENE, other_spp, 0, 1)


def test_a_file_of_the_wrong_size_is_refused(tmp_path):
    _write_request(tmp_path, SETTINGS, 1)
    bigger = RenderSettings(width=5, height=3, spp=8, seed=5)
    with pytest.raises(InputError, match="4x3 pixels where the request is 5x3"):
        files.FileEngine(tmp_path).render_range(SCENE, bigger, 0, 1)


@pytest.mark.parametrize("header, problem", [({"vpt_spp": "8"}, "no 'vpt_seed'"),
                                             ({"vpt_seed": "x", "vpt_spp": "8"}, "not an integer")])
def test_a_file_without_usable_headers_is_refused(tmp_path, header, problem):
    path = tmp_path / "toy_scene" / "bad.exr"
    path.parent.mkdir()
    write_exr(path, np.zeros((3, 4, 3), np.float32), header=header)
    with pytest.raises(InputError, match=problem) as e:
        files.FileEngine(tmp_path).unsupported(SCENE, None)
    assert e.value.path == path


def test_two_files_of_one_replicate_are_refused(tmp_path):
    _write_request(tmp_path, SETTINGS, 1)
    seed = request_seeds(SETTINGS, 0, 1, "vulkan")[0]
    files.write_replicate(tmp_path, SCENE, "copy", np.zeros((3, 4, 3)), seed, SETTINGS.spp)
    with pytest.raises(InputError, match="one file per replicate"):
        files.FileEngine(tmp_path).unsupported(SCENE, None)


def test_the_surface_mask_is_optional(tmp_path):
    _write_request(tmp_path, SETTINGS, 1)
    engine = files.FileEngine(tmp_path)
    assert engine.surface_mask(SCENE, None, SETTINGS) is None
    mask = np.zeros((3, 4), bool)
    mask[1, 2] = True
    files.write_surface(tmp_path, SCENE, mask)
    np.testing.assert_array_equal(engine.surface_mask(SCENE, None, SETTINGS), mask)


def test_bad_arguments_are_bad_input(tmp_path):
    with pytest.raises(InputError, match="needs a folder"):
        files.make(None, files.EngineConfig())
    with pytest.raises(InputError, match="not a folder"):
        files.FileEngine(tmp_path / "missing")
    with pytest.raises(InputError, match="--shader-dir does not apply"):
        files.FileEngine(tmp_path, files.EngineConfig(shader_dir="x"))
