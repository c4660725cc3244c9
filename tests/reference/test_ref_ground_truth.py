"""render_reference: replicate statistics, seeds, non-finite accounting, and the disk cache."""

from __future__ import annotations

import math

import numpy as np
import pytest

from engines.replicates import replicate_seed
from reference import ground_truth
from reference.ground_truth import render_reference
from scenes.errors import InputError
from scenes.model import Camera, Material
from scenes.settings import RenderSettings
from tests.helpers import reference_scenes

SETTINGS = RenderSettings(8, 8, spp=16, max_bounces=2)


def lit_scene(tmp_path, content: bytes = b"v1"):
    """A diffuse quad under a uniform env; one 'scene file' whose content the key must cover."""
    cam = Camera(to_world=np.eye(4), yfov=math.radians(40))
    quad = reference_scenes.quad(center=(0, 0, -3), right=(0.5, 0, 0), up=(0, 0.5, 0))
    scene = reference_scenes.scene_of(
        [quad],
        [Material(name="grey", base_color=(0.5, 0.5, 0.5, 1), metallic=0.0)],
        cam,
        reference_scenes.uniform_env(1.0),
    )
    f = tmp_path / "scene.bin"
    f.write_bytes(content)
    scene.files = [f]
    return scene


def test_replicates_have_distinct_seeds_and_an_unbiased_variance(tmp_path):
    res = render_reference(lit_scene(tmp_path), SETTINGS, replicates=5, cache_dir=tmp_path)
    assert res.seeds == [replicate_seed(0, k, "mitsuba") for k in range(5)] == [0, 1, 2, 3, 4]
    assert res.images.shape == (5, 8, 8, 3)
    assert len({r.tobytes() for r in res.images}) == 5
    stack = res.images.astype(np.float64)
    np.testing.assert_allclose(res.mean, stack.mean(0), rtol=1e-6)
    np.testing.assert_allclose(res.variance_of_mean, stack.var(0, ddof=1) / 5, rtol=1e-4)
    assert res.spp == 16 and res.replicates == 5 and len(res.seconds) == 5
    assert res.nonfinite_pixels == [0] * 5 and res.negative_pixels == [0] * 5
    assert replicate_seed(3, 2, "mitsuba") == 3 * 1_000_003 + 2


def test_second_request_is_a_cache_hit(tmp_path):
    scene = lit_scene(tmp_path)
    first = render_reference(scene, SETTINGS, replicates=3, cache_dir=tmp_path / "c")
    second = render_reference(scene, SETTINGS, replicates=3, cache_dir=tmp_path / "c")
    assert not first.info["cache_hit"] and second.info["cache_hit"]
    assert second.info["cache_key"] == first.info["cache_key"]
    np.testing.assert_array_equal(second.mean, first.mean)
    np.testing.assert_array_equal(second.variance_of_mean, first.variance_of_mean)
    assert second.seconds == first.seconds and second.seeds == first.seeds
    assert sorted(p.suffix for p in (tmp_path / "c").iterdir()) == [".json", ".npz"]


def test_default_cache_dir_honours_vpt_cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path / "root"))
    assert ground_truth.default_cache_dir() == tmp_path / "root" / "reference"
    render_reference(lit_scene(tmp_path), SETTINGS, replicates=2)
    assert any((tmp_path / "root" / "reference").glob("*.npz"))


def test_any_changed_input_invalidates_the_cache(tmp_path):
    scene = lit_scene(tmp_path)
    key = ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb")
    scene.files[0].write_bytes(b"v2")  # touching a scene file's content
    assert ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb") != key
    keys = {ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb")}
    scene.env.pixels = scene.env.pixels * 1.01  # the env map
    keys.add(ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb"))
    scene.env.rotation_y_deg = 10.0
    keys.add(ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb"))
    keys.add(ground_truth.cache_key(scene, SETTINGS, 4, "llvm_ad_rgb"))  # K
    keys.add(ground_truth.cache_key(scene, RenderSettings(8, 8, 16, 2, seed=1), 3, "llvm_ad_rgb"))
    keys.add(ground_truth.cache_key(scene, SETTINGS, 3, "scalar_rgb"))
    scene.materials[0].roughness = 0.3
    keys.add(ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb"))
    assert len(keys) == 7


def test_changing_a_file_renders_again(tmp_path):
    scene = lit_scene(tmp_path)
    render_reference(scene, SETTINGS, replicates=2, cache_dir=tmp_path / "c")
    scene.files[0].write_bytes(b"touched")
    again = render_reference(scene, SETTINGS, replicates=2, cache_dir=tmp_path / "c")
    assert not again.info["cache_hit"]
    scene.env.pixels = np.full_like(scene.env.pixels, 2.0)
    changed = render_reference(scene, SETTINGS, replicates=2, cache_dir=tmp_path / "c")
    assert not changed.info["cache_hit"]
    assert changed.mean[0, 0, 0] == pytest.approx(2.0)  # directly seen env, exactly


def test_no_cache_neither_reads_nor_writes(tmp_path):
    scene = lit_scene(tmp_path)
    res = render_reference(scene, SETTINGS, replicates=2, cache_dir=tmp_path / "c", use_cache=False)
    assert not res.info["cache_hit"] and not (tmp_path / "c").exists()


def test_nonfinite_and_negative_pixels_are_counted_not_dropped(tmp_path, monkeypatch):
    images = iter([np.full((8, 8, 3), 0.5), np.full((8, 8, 3), 0.5)])

    def fake(_scene, _settings, _seed):
        image = next(images).copy()
        image[0, 0, 1] = np.nan
        image[1, 1] = -1.0
        image[2, 2, 2] = np.inf
        return image

    monkeypatch.setattr(ground_truth, "_render_replicate", fake)
    res = render_reference(lit_scene(tmp_path), SETTINGS, replicates=2, use_cache=False)
    assert res.nonfinite_pixels == [2, 2] and res.negative_pixels == [1, 1]
    assert np.isnan(res.mean[0, 0, 1]) and res.mean[1, 1, 0] == -1.0


def test_large_requests_render_in_passes(tmp_path, monkeypatch):
    monkeypatch.setattr(ground_truth, "MAX_SAMPLES_PER_PASS", 8 * 8 * 5)
    res = render_reference(lit_scene(tmp_path), SETTINGS, replicates=2, use_cache=False)
    assert np.all(np.isfinite(res.mean)) and res.mean[0, 0, 0] == pytest.approx(1.0)
    assert ground_truth.pass_seed(7, 0) == 7 and ground_truth.pass_seed(7, 1) != 7


def test_fewer_than_two_replicates_is_an_input_error(tmp_path):
    with pytest.raises(InputError):
        render_reference(lit_scene(tmp_path), SETTINGS, replicates=1)


def test_a_torn_cache_entry_is_rendered_again(tmp_path):
    scene = lit_scene(tmp_path)
    first = render_reference(scene, SETTINGS, replicates=2, cache_dir=tmp_path / "c")
    (tmp_path / "c" / f"{first.info['cache_key']}.npz").write_bytes(b"not an npz")
    again = render_reference(scene, SETTINGS, replicates=2, cache_dir=tmp_path / "c")
    assert not again.info["cache_hit"]
    third = render_reference(scene, SETTINGS, replicates=2, cache_dir=tmp_path / "c")
    assert third.info["cache_hit"]


def test_a_change_to_the_exporter_or_plugin_sources_invalidates_the_cache(tmp_path, monkeypatch):
    """The key hashes the Mitsuba side's own code: an edited plugin is never served stale."""
    scene = lit_scene(tmp_path)
    key = ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb")
    fake = tmp_path / "reference"
    fake.mkdir()
    for name in ground_truth.RENDERING_SOURCES:
        (fake / name).write_bytes((ground_truth.Path(ground_truth.__file__).parent / name)
                                  .read_bytes())
    monkeypatch.setattr(ground_truth, "__file__", str(fake / "ground_truth.py"))
    assert ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb") == key  # same code
    (fake / "gltf_bsdf.py").write_text((fake / "gltf_bsdf.py").read_text() + "\n# edited\n")
    assert ground_truth.cache_key(scene, SETTINGS, 3, "llvm_ad_rgb") != key
