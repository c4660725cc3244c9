"""The Mitsuba engine (reference/engine.py): a range that continues the one just rendered reuses the
loaded Mitsuba scene (one replicate at a time renders what one range does), any other range
loads the scene anew, so a changed export (or a rewritten file) is what renders."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import reference.engine as engine_module
from reference import exporter
from reference.engine import MitsubaEngine
from scenes.settings import RenderSettings
from tests.helpers.executor import small_manifest
from tests.helpers.paths import SCENES

SCENE = SCENES / "two_suns.json"
SETTINGS = RenderSettings(16, 16, spp=8, max_bounces=2, seed=5)


@pytest.fixture
def loads(monkeypatch) -> list[int]:
    """Counts the Mitsuba scenes the engine loads."""
    count: list[int] = []
    load = engine_module.load_reference_scene

    def counted(scene, settings):
        count.append(1)
        return load(scene, settings)

    monkeypatch.setattr(engine_module, "load_reference_scene", counted)
    return count


def test_consecutive_ranges_load_once_and_render_what_one_range_does(loads):
    whole = MitsubaEngine().render_range(SCENE, SETTINGS, 0, 3)
    assert len(loads) == 1
    engine = MitsubaEngine()
    parts = [engine.render_range(SCENE, SETTINGS, k, k + 1) for k in range(3)]
    assert len(loads) == 2  # the three ranges of the second engine: one load
    assert [s for p in parts for s in p.seeds] == whole.seeds
    # equal to float32 rounding: Mitsuba's threads add a pixel's samples in no fixed order
    np.testing.assert_allclose(np.concatenate([p.images for p in parts]), whole.images,
                               rtol=1e-5, atol=1e-7)


def test_a_new_request_loads_anew_and_sees_a_changed_export(loads, monkeypatch):
    engine = MitsubaEngine()
    plain = engine.render_range(SCENE, SETTINGS, 0, 2)
    sensor = exporter._sensor_dict

    def gaussian_sensor(scene, settings):
        d = sensor(scene, settings)
        d["film"]["rfilter"] = {"type": "gaussian"}
        return d

    monkeypatch.setattr(exporter, "_sensor_dict", gaussian_sensor)
    again = engine.render_range(SCENE, SETTINGS, 0, 2)  # starts over: not a continuation
    assert len(loads) == 2
    assert np.abs(again.images - plain.images).max() > 1e-3  # the filter blurs the suns' edges
    engine.render_range(SCENE, replace(SETTINGS, spp=4), 2, 3)
    assert len(loads) == 3  # other settings: another request


def test_a_rewritten_scene_file_is_loaded_again(loads, tmp_path):
    path = small_manifest(tmp_path, "two_suns")
    engine = MitsubaEngine()
    engine.render_range(path, SETTINGS, 0, 1)
    engine.render_range(path, SETTINGS, 1, 2)
    assert len(loads) == 1
    path.write_text(path.read_text() + "\n")  # the same scene, but the file changed
    engine.render_range(path, SETTINGS, 2, 3)
    assert len(loads) == 2
