"""Settings resolution and bounds, decided once in scenes/settings.py."""

from __future__ import annotations

from pathlib import Path

import pytest

from scenes.errors import InputError
from scenes.manifest import Manifest
from scenes.settings import (
    CLI_OPTIONS,
    DEFAULT_MAX_BOUNCES,
    MAX_BOUNCES,
    MAX_SEED,
    MAX_SIDE,
    MAX_SPP,
    RenderSettings,
    resolve_settings,
)


def _manifest(**values) -> Manifest:
    return Manifest(path=Path("m.json"), name="m", gltf=Path("m.gltf"), **values)


def test_a_bare_gltf_gets_what_a_manifest_naming_only_its_gltf_gets():
    bare, named = resolve_settings(None), resolve_settings(_manifest())
    assert bare == named
    assert (bare.width, bare.height, bare.max_bounces, bare.seed) == (64, 64,
                                                                      DEFAULT_MAX_BOUNCES, 0)


def test_overrides_beat_the_manifest_which_beats_the_defaults():
    m = _manifest(width=96, height=48, spp=7, max_bounces=3, directional_lights=True)
    s = resolve_settings(m)
    assert (s.width, s.height, s.spp, s.max_bounces, s.directional_lights) == (96, 48, 7, 3, True)
    s = resolve_settings(m, width=10, spp=2, max_bounces=0, seed=5)
    assert (s.width, s.height, s.spp, s.max_bounces, s.seed) == (10, 48, 2, 0, 5)


@pytest.mark.parametrize(("field", "value", "message"), [
    ("width", MAX_SIDE + 1, f"width {MAX_SIDE + 1} is outside 1..{MAX_SIDE}"),
    ("height", 0, "height 0 is outside"),
    ("spp", MAX_SPP + 1, f"spp {MAX_SPP + 1} is outside 1..{MAX_SPP}"),
    ("max_bounces", MAX_BOUNCES + 1, f"max_bounces {MAX_BOUNCES + 1} is outside 0..64"),
    ("max_bounces", -1, "max_bounces -1 is outside"),
    ("seed", MAX_SEED + 1, "seed 4294967296 is outside 0..4294967295"),
    ("width", 2.0, "width 2.0 must be an int"),
])
def test_validate_enforces_lower_and_upper_bounds(field, value, message):
    s = RenderSettings(**{"width": 8, "height": 8, "spp": 1, field: value})
    with pytest.raises(InputError, match=message):
        s.validate()


def test_the_pixel_bound_holds_for_the_python_api_and_names_the_options():
    s = RenderSettings(8192, 8192, 1)  # each side within MAX_SIDE, 4x MAX_PIXELS in all
    with pytest.raises(InputError, match="width/height 8192x8192 is 67108864 pixels"):
        s.validate()
    with pytest.raises(InputError, match="--width/--height 8192x8192") as err:
        s.validate("scene.gltf", CLI_OPTIONS)
    assert err.value.path == Path("scene.gltf")


def test_the_bounds_accept_their_extremes():
    """The companion of the refusals: the largest allowed values pass."""
    RenderSettings(4096, 4096, MAX_SPP, max_bounces=MAX_BOUNCES, seed=MAX_SEED).validate()
    RenderSettings(MAX_SIDE, 1, 1, max_bounces=0, seed=0).validate()
