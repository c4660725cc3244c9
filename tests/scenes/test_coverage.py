"""The coverage table (scenes/coverage.py, `vpt coverage`): every feature the loader and the
pass accept has a scene of the validate corpus; the detectors find what a hand-built scene
holds and nothing else; dropping a scene from the corpus makes the command name what it lost.
"""

from __future__ import annotations

import dataclasses
import math
import re
import typing
from pathlib import Path

import pytest

from oracle.cli.main import main
from oracle.verdicts.image import coverage as verdicts_coverage
from oracle.verdicts.image.coverage import COVERAGE_TABLE_FEATURES, collect, validate_spec
from oracle.verdicts.image.validate import corpus
from scenes import gltf_loader
from scenes import procedural as pg
from scenes import textures as tx
from scenes.corpus import SceneSpec
from scenes.coverage import (
    SPEC_CONSTANTS,
    closed_form_manifests,
    report,
    scene_facts,
    table,
    uncovered,
)
from scenes.generate import write_scene
from scenes.gltf_builder import GltfBuilder, MaterialSpec
from scenes.model import AlphaMode, Material, TextureRef
from scenes.transforms import look_at
from tests.helpers.paths import REPO
from vulkan_pt.specialization import CONSTANTS

ROOT = REPO
BINDINGS = ROOT / "vulkan_pt" / "shaders" / "include" / "bindings.glsl"


@pytest.fixture(scope="module")
def facts():
    return collect()


def test_every_feature_has_a_validate_scene(facts):
    rows = table(facts, COVERAGE_TABLE_FEATURES)
    assert {f.name for f in facts} == {p.stem for p in corpus()}
    assert uncovered(rows, COVERAGE_TABLE_FEATURES) == [], \
        "features without a validate scene (add one to scenes/corpus.py)"
    # A declared gap that a scene now reaches is stale: drop the gap.
    assert [ft.name for ft in COVERAGE_TABLE_FEATURES if ft.gap and rows[ft.name]] == []


def test_committed_table_is_current(facts):
    closed = collect(closed_form_manifests(Path(gltf_loader.__file__).parent))
    text = report(facts, closed, COVERAGE_TABLE_FEATURES)[0]
    assert (ROOT / "docs" / "coverage.md").read_text() == text, \
        "docs/coverage.md is stale: vpt coverage --markdown docs/coverage.md"


def test_every_loader_and_pass_option_has_a_feature():
    """Derived from the code, not listed by hand: a new texture slot, alpha mode, wrap mode,
    supported extension or specialization constant fails here until it has a feature."""
    constants = re.findall(r"constant_id = \d+\) const bool (\w+)", BINDINGS.read_text())
    assert tuple(constants) == CONSTANTS == SPEC_CONSTANTS
    hints = typing.get_type_hints(Material)
    slots = [f.name for f in dataclasses.fields(Material) if TextureRef in typing.get_args(
        hints[f.name])]
    assert len(slots) == 4
    wanted = ({f"texture:{s}" for s in slots}
              | {f"alpha:{m.name}" for m in AlphaMode if m != AlphaMode.OPAQUE}
              | {f"wrap:{m}" for m in gltf_loader._WRAP_MODES}
              | {f"ext:{e}" for e in gltf_loader.SUPPORTED_EXTENSIONS}
              | {f"spec:{c}={v}" for c in constants for v in (0, 1)})
    covered = {key for ft in COVERAGE_TABLE_FEATURES for key in ft.covers}
    assert wanted - covered == set()


def _hand_built(out: Path) -> Path:
    """Two cards facing the camera, lit by a directional light from behind the camera, with
    nothing else in the scene (bounce and shadow rays all escape): a MASK textured card, and a
    normal-mapped emissive card (texture, strength 2, tangent w = -1) under a mirrored,
    non-uniform scale."""
    b = GltfBuilder()
    f_tex = b.add_texture("f", tx.quadrant_f(16))
    mask = b.add_material(MaterialSpec("mask", base_color_texture=f_tex, alpha_mode="MASK"))
    bumps = b.add_texture("bumps", tx.dome_normal_map(16))
    glow = b.add_texture("glow", tx.stripes(16, 2, (1, 1, 1), (0.5, 0.5, 0.5)))
    lit = b.add_material(MaterialSpec("lit", normal_texture=bumps, normal_scale=0.5,
                                      emissive=(1, 1, 1), emissive_strength=2.0,
                                      emissive_texture=glow))
    m = b.add_mesh("mask_card", material=mask, **pg.quad(1.0, 1.0).arrays())
    b.add_node("mask_card", mesh=m, translation=(-0.6, 0.0, 0.0))
    flipped = pg.quad(1.0, 1.0, (0.0, 1.0, 1.0, 0.0))  # v mirrored: tangent w = -1
    m = b.add_mesh("lit_card", material=lit, **flipped.arrays())
    b.add_node("lit_card", mesh=m, translation=(0.6, 0.0, 0.0), scale=(-0.5, 1.0, 1.0))
    light = b.add_directional_light("sun", (1, 1, 1), 1.0)
    b.add_node("sun", light=light)  # identity: shines along -Z, onto the cards' fronts
    cam = b.add_camera(math.radians(40.0), 1.0)
    t, r = look_at((0, 0, 3), (0, 0, 0))
    b.add_node("camera", camera=cam, translation=t, rotation=r)
    spec = SceneSpec("hand_built", b, None, 32, 32, spp=1, max_bounces=1,
                     directional_lights=True, tests=["validate"], description="")
    write_scene(spec, out)
    return out / "hand_built.json"


def test_detectors_find_what_a_hand_built_scene_holds(tmp_path):
    hand_built = scene_facts(_hand_built(tmp_path), validate_spec)
    found = {ft.name for ft in COVERAGE_TABLE_FEATURES if ft.detect(hand_built)}
    assert found == {
        "spec HAS_ENV=0", "spec ENV_NEE=0", "spec HAS_LIGHTS=1", "spec HAS_TEXTURES=1",
        "spec HAS_ALPHA=1", "spec USE_PCG=0", "spec WRITE_AUX=0", "spec HAS_NORMAL_TEXTURES=1",
        "spec HAS_EMISSIVE_TEXTURES=1", "path length 1",
        "texture base color",
        "texture normal", "texture emissive", "normal scale != 1", "tangent w = -1",
        "MASK in camera", "single-sided front", "emissive texture strength",
        "mirrored instance", "non-uniform scale", "directional, no env",
        "directional lights 1",
    }


def test_dropping_a_scene_names_the_features_it_carried(monkeypatch, capsys):
    kept = [p for p in corpus() if p.stem != "texture_wrap"]
    monkeypatch.setattr(verdicts_coverage, "corpus", lambda: kept)
    assert main(["coverage"]) == 1
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last == ("vpt coverage: 3 feature(s) without a scene: path length 1, "
                    "wrap CLAMP_TO_EDGE, wrap MIRRORED_REPEAT")


def test_every_loader_convention_is_reached_by_a_closed_form_scene():
    from scenes.coverage import CONVENTIONS

    facts = collect(closed_form_manifests(Path(gltf_loader.__file__).parent))
    rows = table(facts, CONVENTIONS)
    assert uncovered(rows, CONVENTIONS) == []
    # ...and the detectors can say no: the validate corpus's cornell box (a square image, no
    # texture transform, no MASK, no quantization) reaches none of them
    plain = table(collect([Path(gltf_loader.__file__).parent / "cornell.json"]), CONVENTIONS)
    assert not any(plain.values())
