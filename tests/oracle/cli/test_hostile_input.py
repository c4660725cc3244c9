"""Hostile input through every entry point of `vpt`: malformed glTF, lying headers,
escaping URIs, absurd sizes and options, unwritable outputs. Each row must end with exactly one
line on stderr naming the file (or the option) and the problem, exit code 2 (3 where the
machine cannot run the command, in their own table), no traceback, nothing written, and — for
size attacks — memory bounded: the refusal must come from the header, not from an allocation.

A row is a command, an argv builder, the input it makes and the expected message fragments.
Scene inputs run through every command that reads a scene (SCENE_COMMANDS): a new command
(`validate`, `report`) is one entry there, plus its own option rows.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import resource
import subprocess
import sys
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import tests.helpers.hostile_inputs as h
from oracle.cli.main import main

Maker = Callable[[Path], Path]
Argv = Callable[[Path, Path], list[str]]  # (the input the maker made, the output folder)

# Size attacks: Python/numpy allocations during the command (tracemalloc peak) and the growth
# of the process's peak RSS. An unbounded attack here would take gigabytes (2^31 vertices:
# 24 GiB; a 16384^2 render: 20 GiB; a 16384^2 texture: 1 GiB).
TRACED_PEAK_BOUND = 128 << 20
RSS_GROWTH_BOUND = 256 << 20


@dataclass(frozen=True)
class Row:
    id: str
    argv: Argv
    make_input: Maker
    names: str  # fragment naming the file or the option
    problem: str  # fragment naming the problem (case-insensitive)
    exit_code: int = 2
    size_attack: bool = False


@dataclass(frozen=True)
class SceneCase:
    """A broken scene: expanded into one row per command in SCENE_COMMANDS."""

    id: str
    make_input: Maker
    names: str
    problem: str
    size_attack: bool = False


SCENE_COMMANDS: dict[str, Argv] = {
    "render": lambda scene, out: [
        "render", str(scene), "--spp", "1", "--width", "8", "--height", "8",
        "--no-progress", "-o", str(out / "image.exr"), "--stats-json", str(out / "stats.json"),
    ],
    "export": lambda scene, out: [
        "export", str(scene), "--width", "8", "--height", "8", "-o", str(out / "xml"),
    ],
    "reference": lambda scene, out: [
        "reference", str(scene), "--width", "8", "--height", "8", "--spp", "1",
        "--replicates", "2", "-o", str(out / "ref.exr"), "--json", str(out / "ref.json"),
    ],
    "bench": lambda scene, out: [
        "bench", "--scene", str(scene), "--size", "8", "--frames", "1",
        "--blas-triangles", "2", "--json", str(out / "bench.json"),
    ],
    "validate": lambda scene, out: [
        "validate", str(scene), "--json", str(out / "v.json"), "--junit", str(out / "v.xml"),
    ],
    "converge": lambda scene, out: ["converge", str(scene), "--quick", "-o", str(out / "conv")],
    "report": lambda scene, out: ["report", str(scene), "--quick", "-o", str(out / "report")],
}
ENV_COMMANDS = ("render", "export", "reference")  # the commands with --env


def _big_int_count(doc: h.Doc) -> None:
    h.accessor(doc, "POSITION")["count"] = 2**31


def _camera_out_of_range(doc: h.Doc) -> None:
    doc["nodes"][1]["camera"] = 7  # a file without any camera is framed automatically instead


def _cycle(doc: h.Doc) -> None:
    doc["nodes"][0]["children"] = [1]
    doc["nodes"][1]["children"] = [0]


def _zero_filled(doc: h.Doc) -> None:
    position = h.accessor(doc, "POSITION")
    del position["bufferView"]
    position["count"] = 100_000_000  # 1.2 GB of zeros the file does not contain
    del h.primitive(doc)["indices"]


def _indices_read_from_normals(doc: h.Doc) -> None:
    """The index accessor pointed at the normals: (0, 0, 1.0f) reads as index 0x3f800000."""
    h.accessor(doc, "indices")["bufferView"] = h.accessor(doc, "NORMAL")["bufferView"]


def _float_indices(doc: h.Doc) -> None:
    h.accessor(doc, "indices")["componentType"] = 5126


def _texcoord_not_normalized(doc: h.Doc) -> None:
    h.accessor(doc, "TEXCOORD_0")["componentType"] = 5123


def _huge_literal(text: str) -> str:
    return text.replace('"count": 3', '"count": 1' + "0" * 5000, 1)


def _huge_literal_scene(folder: Path) -> Path:
    path = h.valid_scene(folder)
    path.write_text(_huge_literal(json.dumps(json.loads(path.read_text()))))
    return path


def _garbage_png() -> bytes:
    return b"\x89PNG\r\n\x1a\n" + b"not a png at all" * 8


SCENE_CASES = [
    # -- JSON
    SceneCase("malformed-json",
              h.raw_file("broken.gltf", '{"asset": {"version": "2.0"}, "nodes": ['),
              "broken.gltf", "json"),
    SceneCase("json-nested-too-deeply", h.raw_file("deep.gltf", "[" * 100_000),
              "deep.gltf", "nested too deeply"),
    SceneCase("json-top-level-array", h.raw_file("array.gltf", "[1, 2, 3]"),
              "array.gltf", "not a JSON object"),
    SceneCase("json-not-utf8", h.raw_file("latin1.gltf", b'{"asset": "\xe9t\xe9"}'),
              "latin1.gltf", "not UTF-8"),
    SceneCase("json-over-size-limit", h.json_over_limit, "huge.gltf", "exceeds the limit",
              size_attack=True),
    SceneCase("json-5000-digit-integer", _huge_literal_scene, "scene.gltf", "malformed glTF"),
    SceneCase("missing-asset-version", h.edited(lambda d: d.pop("asset")), "scene.gltf",
              "asset.version"),
    SceneCase("gltf-version-3", h.edited(h.setting(lambda d: d["asset"], version="3.0")),
              "scene.gltf", "version 3.0 unsupported"),
    SceneCase("unsupported-required-extension",
              h.edited(lambda d: d.update(extensionsUsed=["KHR_draco_mesh_compression"],
                                          extensionsRequired=["KHR_draco_mesh_compression"])),
              "scene.gltf", "KHR_draco_mesh_compression"),
    # -- structure
    SceneCase("node-cycle", h.edited(_cycle), "scene.gltf", "cycle"),
    SceneCase("camera-out-of-range", h.edited(_camera_out_of_range), "scene.gltf",
              "cameras[7], out of range"),
    SceneCase("points-primitive", h.edited(h.setting(h.primitive, mode=0)), "scene.gltf",
              "mode 0 unsupported"),
    # -- accessors, buffer views, indices
    SceneCase("accessor-index-out-of-range",
              h.edited(lambda d: h.primitive(d)["attributes"].update(POSITION=99)),
              "scene.gltf", "accessors[99], out of range"),
    SceneCase("buffer-view-index-out-of-range",
              h.edited(h.setting(lambda d: h.accessor(d, "POSITION"), bufferView=7)),
              "scene.gltf", "bufferViews[7], out of range"),
    SceneCase("accessor-count-2^31", h.edited(_big_int_count), "scene.gltf", "absurd count",
              size_attack=True),
    SceneCase("accessor-past-end-of-view",
              h.edited(h.setting(lambda d: h.accessor(d, "NORMAL"), count=1000)),
              "scene.gltf", "1000 elements need"),
    SceneCase("accessor-negative-offset",
              h.edited(h.setting(lambda d: h.accessor(d, "NORMAL"), byteOffset=-12)),
              "scene.gltf", "bufferView 1"),
    SceneCase("view-past-end-of-buffer",
              h.edited(h.setting(lambda d: h.view_of(d, "indices"), byteLength=4096)),
              "scene.gltf", "out of range of buffer 0"),
    SceneCase("buffer-shorter-than-declared",
              h.edited(h.setting(lambda d: d["buffers"][0], byteLength=1 << 40)),
              "scene.gltf", "byteLength 1099511627776 but only"),
    SceneCase("zero-filled-accessor-1.2GB", h.edited(_zero_filled), "scene.gltf",
              "without a bufferView", size_attack=True),
    SceneCase("index-out-of-range", h.edited(_indices_read_from_normals), "scene.gltf",
              "index 1065353216 at position 2 out of bounds (3 vertices)"),
    SceneCase("index-count-not-multiple-of-3",
              h.edited(h.setting(lambda d: h.accessor(d, "indices"), count=2)),
              "scene.gltf", "not a multiple of 3"),
    SceneCase("float-indices", h.edited(_float_indices), "scene.gltf",
              "indices must be unsigned"),
    SceneCase("position-unsigned-short",
              h.edited(h.setting(lambda d: h.accessor(d, "POSITION"), componentType=5123)),
              "scene.gltf", "not allowed for POSITION"),
    SceneCase("texcoord-integer-not-normalized", h.edited(_texcoord_not_normalized),
              "scene.gltf", "must be normalized"),
    SceneCase("unknown-component-type",
              h.edited(h.setting(lambda d: h.accessor(d, "NORMAL"), componentType=5130)),
              "scene.gltf", "unknown componentType 5130"),
    SceneCase("byte-stride-overlapping-elements",
              h.edited(h.setting(lambda d: h.view_of(d, "POSITION"), byteStride=4)),
              "scene.gltf", "would overlap"),
    SceneCase("byte-stride-not-multiple-of-4",
              h.edited(h.setting(lambda d: h.view_of(d, "POSITION"), byteStride=14)),
              "scene.gltf", "multiple of 4"),
    SceneCase("byte-stride-over-252",
              h.edited(h.setting(lambda d: h.view_of(d, "POSITION"), byteStride=4096)),
              "scene.gltf", "multiple of 4 in [4, 252]"),
    # -- non-finite geometry
    SceneCase("nan-position", h.with_positions(np.float32([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]])),
              "scene.gltf", "non-finite (NaN or Inf) position at vertex 1"),
    SceneCase("inf-position", h.with_positions(np.float32([[0, 0, 0], [1, 0, 0], [0, np.inf, 0]])),
              "scene.gltf", "position at vertex 2"),
    SceneCase("nan-normal", h.with_normals(np.float32([[0, 0, 1], [0, 0, np.nan], [0, 0, 1]])),
              "scene.gltf", "values in NORMAL"),
    SceneCase("inf-normal", h.with_normals(np.float32([[0, 0, -np.inf], [0, 0, 1], [0, 0, 1]])),
              "scene.gltf", "values in NORMAL"),
    # -- URIs
    SceneCase("buffer-uri-dot-dot", h.buffer_uri(lambda t: "../outside/scene.bin"),
              "scene.gltf", "outside the scene folder"),
    SceneCase("buffer-uri-absolute", h.buffer_uri(str), "scene.gltf", "absolute URI"),
    SceneCase("buffer-uri-percent-encoded", h.buffer_uri(lambda t: "%2e%2e%2Foutside%2Fscene.bin"),
              "scene.gltf", "outside the scene folder"),
    SceneCase("buffer-uri-encoded-absolute",
              h.buffer_uri(lambda t: "%2F" + str(t).lstrip("/").replace("/", "%2F")),
              "scene.gltf", "absolute URI"),
    SceneCase("buffer-symlink-out-of-folder", h.symlinked_buffer, "scene.gltf",
              "outside the scene folder"),
    SceneCase("image-uri-encoded-escape", h.image_uri_outside, "scene.gltf",
              "outside the scene folder"),
    SceneCase("buffer-uri-nul", h.buffer_uri(lambda t: "scene%00.bin"), "scene.gltf",
              "NUL character"),
    SceneCase("buffer-uri-remote", h.buffer_uri(lambda t: "https://example.com/scene.bin"),
              "scene.gltf", "remote URI"),
    SceneCase("data-uri-over-limit", h.data_uri_over_limit, "scene.gltf",
              "exceeds the limit of 16777216 bytes", size_attack=True),
    SceneCase("data-uri-not-base64",
              h.edited(h.setting(lambda d: d["buffers"][0], uri="data:application/gltf,AAAA")),
              "scene.gltf", "only base64"),
    SceneCase("data-uri-bad-base64",
              h.edited(h.setting(lambda d: d["buffers"][0],
                                 uri="data:application/octet-stream;base64,@@@@")),
              "scene.gltf", "bad base64"),
    # -- missing files
    SceneCase("missing-scene", lambda folder: folder / "absent.gltf", "absent.gltf", "not found"),
    SceneCase("scene-is-a-folder", h.folder_named("dir.gltf"), "dir.gltf", "not found"),
    SceneCase("unknown-scene-suffix", h.raw_file("scene.obj", "v 0 0 0"), "scene.obj",
              "unknown scene type"),
    SceneCase("missing-buffer-file", h.missing_file("scene.bin"), "scene.bin", "file not found"),
    SceneCase("missing-texture-file",
              h.edited(lambda d: d["images"][0].update(uri="nowhere.png"), texture=True),
              "nowhere.png", "not found"),
    # -- images
    SceneCase("texture-undecodable", h.with_texture_bytes(_garbage_png()), "scene_albedo.png",
              "cannot decode"),
    SceneCase("texture-truncated", h.with_texture_bytes(h.truncated_png()), "scene_albedo.png",
              "cannot decode"),
    SceneCase("texture-gif", h.with_texture_bytes(h.gif_bytes()),
              "scene_albedo.png", "image format GIF unsupported"),
    SceneCase("texture-0x0", h.with_texture_bytes(h.png_bytes(0, 0, b"")), "scene_albedo.png",
              "0x0"),
    SceneCase("texture-65536x1", h.with_texture_bytes(h.png_bytes(65536, 1)), "scene_albedo.png",
              "65536x1 texture exceeds 16384x16384", size_attack=True),
    SceneCase("texture-16384x16384-header-only",
              h.with_texture_bytes(h.png_bytes(16384, 16384, b"")), "scene_albedo.png",
              "more than 67108864 texels", size_attack=True),
    # -- GLB
    SceneCase("glb-bad-magic", h.bad_magic_glb, "scene.glb", "bad magic"),
    SceneCase("glb-truncated", h.truncated_glb, "scene.glb", "truncated GLB"),
    SceneCase("glb-length-lies", h.glb_file(declared_length=1 << 31), "scene.glb",
              "truncated GLB: header says 2147483648 bytes"),
    SceneCase("glb-chunk-past-end", h.glb_file(json_chunk=1 << 30), "scene.glb",
              "runs past the end"),
    # -- manifests
    SceneCase("manifest-gltf-missing", h.manifest(gltf="gone.gltf"), "gone.gltf", "not found"),
    SceneCase("manifest-width-absurd", h.manifest(width=100_000), "scene.json", "'width'"),
    SceneCase("manifest-spp-zero", h.manifest(spp=0), "scene.json", "'spp' 0"),
    SceneCase("manifest-nested-too-deeply", h.raw_file("deep.json", "{\"a\":" * 100_000),
              "deep.json", "nested too deeply"),
    # -- the message itself
    SceneCase("newline-in-file-name", h.raw_file("evil\nname.gltf", "{"), "evil\\nname.gltf",
              "json"),
]

ENV_CASES = [
    SceneCase("env-nan-texel", h.env_exr(h.env_pixels(np.nan, (3, 5, 1)), "nan_env.exr"),
              "nan_env.exr", "nan"),
    SceneCase("env-inf-texel", h.env_exr(h.env_pixels(np.inf, (0, 0, 0))), "env.exr", "Inf"),
    SceneCase("env-negative", h.env_exr(h.env_pixels(-1.0)), "env.exr", "negative"),
    SceneCase("env-missing", lambda folder: h.valid_scene(folder).with_name("gone.exr"),
              "gone.exr", "not found"),
    SceneCase("env-garbage-exr", h.env_file("env.exr", b"v/1\x01" + b"\0" * 64), "env.exr",
              "cannot read OpenEXR"),
    SceneCase("env-hdr-100000x100000-header", h.env_file("env.hdr", h.hdr_header(100_000, 100_000)),
              "env.hdr", "exceeds the limit", size_attack=True),
    SceneCase("env-hdr-65536x1", h.env_file("env.hdr", h.hdr_header(65536, 1)), "env.hdr",
              "65536x1 exceeds"),
    SceneCase("env-hdr-truncated", h.env_file("env.hdr", h.hdr_header(16, 8, b"\x80" * 40)),
              "env.hdr", "truncated"),
    SceneCase("env-1x1", h.env_file("env.hdr", h.hdr_header(1, 1, b"\x80\x80\x80\x81")),
              "env.hdr", "too small"),
    SceneCase("env-png", h.env_file("env.png", h.png_bytes(4, 2)), "env.png",
              "unsupported environment map format"),
]


def _scene_rows() -> list[Row]:
    rows = [
        Row(f"{command}:{case.id}", argv, case.make_input, case.names, case.problem,
            size_attack=case.size_attack)
        for case in SCENE_CASES
        for command, argv in SCENE_COMMANDS.items()
    ]
    for case in ENV_CASES:
        for command in ENV_COMMANDS:
            rows.append(Row(f"{command}:{case.id}", _with_env(SCENE_COMMANDS[command]),
                            case.make_input, case.names, case.problem,
                            size_attack=case.size_attack))
    return rows


def _with_env(scene_argv: Argv) -> Argv:
    """The env makers return the env map; the valid scene lies beside it."""
    return lambda env, out: [*scene_argv(env.parent / f"{h.SCENE}.gltf", out), "--env", str(env)]


def _with(command: str, *extra: str) -> Argv:
    """A scene command's argv with ``extra`` appended (argparse: the last value wins)."""
    return lambda scene, out: [*SCENE_COMMANDS[command](scene, out), *extra]


def _file_in_place_of_folder(folder: Path) -> Path:
    """The valid scene, and a regular file ``blocker`` where an output folder would go."""
    (folder.parent / "out").mkdir(exist_ok=True)
    (folder.parent / "out" / "blocker").write_text("a file, not a folder")
    return h.valid_scene(folder)


def _folder_in_place_of_file(folder: Path) -> Path:
    (folder.parent / "out" / "image.exr").mkdir(parents=True)
    return h.valid_scene(folder)


def _no_input(folder: Path) -> Path:
    return folder


LONG_NAME = "x" * 300 + ".exr"

OPTION_ROWS = [
    # render
    Row("render:--width-0", _with("render", "--width", "0"), h.valid_scene, "scene.gltf",
        "--width"),
    Row("render:--spp--3", _with("render", "--spp", "-3"), h.valid_scene, "scene.gltf", "--spp"),
    Row("render:--spp-0", _with("render", "--spp", "0"), h.valid_scene, "--spp 0", "outside"),
    Row("render:--height-100000", _with("render", "--height", "100000"), h.valid_scene,
        "scene.gltf", "--height"),
    Row("render:16384x16384", _with("render", "--width", "16384", "--height", "16384"),
        h.valid_scene, "--width/--height 16384x16384", "4096x4096", size_attack=True),
    Row("render:--spp-2^40", _with("render", "--spp", str(2**40)), h.valid_scene, "--spp",
        "outside 1..16777216"),
    Row("render:--spp-not-a-number", _with("render", "--spp", "many"), h.valid_scene,
        "--spp", "invalid int value"),
    Row("render:--seed--1", _with("render", "--seed", "-1"), h.valid_scene, "--seed -1",
        "outside"),
    Row("render:--seed-2^32", _with("render", "--seed", str(2**32)), h.valid_scene,
        "--seed 4294967296", "outside"),
    Row("render:--max-bounces--1", _with("render", "--max-bounces", "-1"), h.valid_scene,
        "--max-bounces -1", "outside"),
    Row("render:--max-bounces-65", _with("render", "--max-bounces", "65"), h.valid_scene,
        "--max-bounces 65", "outside 0..64"),
    Row("render:--max-clamp-nan", _with("render", "--max-clamp", "nan"), h.valid_scene,
        "--max-clamp nan", "finite"),
    Row("render:--max-clamp--1", _with("render", "--max-clamp", "-1"), h.valid_scene,
        "--max-clamp -1", "finite"),
    Row("render:--denoise-every--1", _with("render", "--denoise-every", "-1"), h.valid_scene,
        "--denoise-every -1", "outside"),
    Row("render:--sampler-bogus", _with("render", "--sampler", "bogus"), h.valid_scene,
        "--sampler", "invalid choice"),
    Row("render:-o-under-a-file",
        lambda s, out: [*SCENE_COMMANDS["render"](s, out), "-o", str(out / "blocker" / "a.exr")],
        _file_in_place_of_folder, "-o/--output", "under the file"),
    Row("render:-o-is-a-folder", _with("render"), _folder_in_place_of_file, "image.exr",
        "is a folder"),
    Row("render:-o-not-exr", lambda s, out: [*SCENE_COMMANDS["render"](s, out), "-o",
                                              str(out / "image.png")],
        h.valid_scene, "image.png", "must name a .exr file"),
    Row("render:-o-name-too-long", lambda s, out: [*SCENE_COMMANDS["render"](s, out), "-o",
                                                    str(out / LONG_NAME)],
        h.valid_scene, "-o/--output", "longer than 255 bytes"),
    Row("render:--stats-json-under-a-file",
        lambda s, out: [*SCENE_COMMANDS["render"](s, out), "--stats-json",
                        str(out / "blocker" / "s.json")],
        _file_in_place_of_folder, "--stats-json", "under the file"),
    Row("render:default-output-under-a-file",
        lambda s, out: ["render", str(s), "--spp", "1", "--width", "8", "--height", "8",
                        "--no-progress"],
        lambda folder: (folder.parent / "cwd" / "out").write_text("") or h.valid_scene(folder),
        "out/scene.exr", "under the file"),
    # reference
    Row("reference:--replicates-1", _with("reference", "--replicates", "1"), h.valid_scene,
        "--replicates 1", "outside 2..256"),
    Row("reference:--replicates-0", _with("reference", "--replicates", "0"), h.valid_scene,
        "--replicates 0", "outside"),
    Row("reference:--replicates--4", _with("reference", "--replicates", "-4"), h.valid_scene,
        "--replicates -4", "outside"),
    Row("reference:--replicates-10^9", _with("reference", "--replicates", str(10**9)),
        h.valid_scene, "--replicates 1000000000", "outside 2..256", size_attack=True),
    Row("reference:replicates-times-pixels",
        _with("reference", "--replicates", "64", "--width", "1024", "--height", "1024"),
        h.valid_scene, "--replicates 64", "replicate pixels", size_attack=True),
    Row("reference:--spp-0", _with("reference", "--spp", "0"), h.valid_scene, "--spp 0",
        "outside"),
    Row("reference:16384x16384", _with("reference", "--width", "16384", "--height", "16384"),
        h.valid_scene, "--width/--height", "4096x4096", size_attack=True),
    Row("reference:-o-under-a-file",
        lambda s, out: [*SCENE_COMMANDS["reference"](s, out), "-o", str(out / "blocker" / "r.exr")],
        _file_in_place_of_folder, "-o/--output", "under the file"),
    Row("reference:--json-under-a-file",
        lambda s, out: [*SCENE_COMMANDS["reference"](s, out), "--json",
                        str(out / "blocker" / "r.json")],
        _file_in_place_of_folder, "--json", "under the file"),
    # export
    Row("export:-o-is-a-file",
        lambda s, out: [*SCENE_COMMANDS["export"](s, out), "-o", str(out / "blocker")],
        _file_in_place_of_folder, "blocker", "exists and is not a folder"),
    Row("export:-o-under-a-file",
        lambda s, out: [*SCENE_COMMANDS["export"](s, out), "-o", str(out / "blocker" / "xml")],
        _file_in_place_of_folder, "-o/--output", "under the file"),
    Row("export:--height-0", _with("export", "--height", "0"), h.valid_scene, "--height 0",
        "outside"),
    # chi2 (options only: the grid runs on lavapipe, so every refusal comes before the device)
    Row("chi2:--samples-0", lambda _, out: ["chi2", "--samples", "0"], _no_input,
        "--samples 0", "outside"),
    Row("chi2:--samples--5", lambda _, out: ["chi2", "--samples", "-5"], _no_input,
        "--samples -5", "outside"),
    Row("chi2:--samples-2^40", lambda _, out: ["chi2", "--samples", str(2**40)], _no_input,
        "--samples", "outside 10000..67108864", size_attack=True),
    Row("chi2:--alpha-0", lambda _, out: ["chi2", "--alpha", "0"], _no_input, "--alpha 0",
        "(0, 1)"),
    Row("chi2:--alpha-nan", lambda _, out: ["chi2", "--alpha", "nan"], _no_input,
        "--alpha nan", "(0, 1)"),
    Row("chi2:--theta-inf", lambda _, out: ["chi2", "--theta", "inf"], _no_input,
        "--theta inf", "finite"),
    Row("chi2:no-grid-point", lambda _, out: ["chi2", "--theta", "1.234"], _no_input,
        "--theta 1.234", "no grid point matches"),
    Row("chi2:--lobe-bogus", lambda _, out: ["chi2", "--lobe", "bogus"], _no_input, "--lobe",
        "invalid choice"),
    Row("chi2:--shader-dir-missing",
        lambda _, out: ["chi2", "--shader-dir", str(out / "no-shaders")], _no_input,
        "no-shaders", "--shader-dir is not a folder"),
    Row("chi2:--json-under-a-file",
        lambda _, out: ["chi2", "--json", str(out / "blocker" / "c.json")],
        _file_in_place_of_folder, "--json", "under the file"),
    Row("chi2:--dump-dir-is-a-file", lambda _, out: ["chi2", "--dump-dir", str(out / "blocker")],
        _file_in_place_of_folder, "--dump-dir", "exists and is not a folder"),
    Row("chi2:--keep-tables-unknown",
        lambda _, out: ["chi2", "--keep-tables", "specular,r=7"], _no_input,
        "--keep-tables", "no grid point specular,r=7"),
    # checks (options only, like chi2)
    Row("checks:--env-samples-0", lambda _, out: ["checks", "--env-samples", "0"], _no_input,
        "--env-samples 0", "outside"),
    Row("checks:--env-samples-2^40", lambda _, out: ["checks", "--env-samples", str(2**40)],
        _no_input, "--env-samples", "outside 10000..67108864", size_attack=True),
    Row("checks:--shader-dir-missing",
        lambda _, out: ["checks", "--shader-dir", str(out / "no-shaders")], _no_input,
        "no-shaders", "--shader-dir is not a folder"),
    Row("checks:--json-under-a-file",
        lambda _, out: ["checks", "--json", str(out / "blocker" / "c.json")],
        _file_in_place_of_folder, "--json", "under the file"),
    # bench
    Row("bench:--size-0", _with("bench", "--size", "0"), h.valid_scene, "--size 0", "outside"),
    Row("bench:--size--256", _with("bench", "--size", "-256"), h.valid_scene, "--size -256",
        "outside"),
    Row("bench:--size-16384", _with("bench", "--size", "16384"), h.valid_scene,
        "--size 16384x16384", "4096x4096", size_attack=True),
    Row("bench:--frames-0", _with("bench", "--frames", "0"), h.valid_scene, "--frames 0",
        "outside"),
    Row("bench:--blas-triangles-0", _with("bench", "--blas-triangles", "0"), h.valid_scene,
        "--blas-triangles 0", "outside"),
    Row("bench:--blas-triangles-10^12", _with("bench", "--blas-triangles", str(10**12)),
        h.valid_scene, "--blas-triangles", "outside 2..16777216", size_attack=True),
    Row("bench:--json-under-a-file",
        lambda s, out: [*SCENE_COMMANDS["bench"](s, out), "--json",
                        str(out / "blocker" / "b.json")],
        _file_in_place_of_folder, "--json", "under the file"),
    Row("bench:--spp-0", _with("bench", "--compare", "--spp", "0"), h.valid_scene, "--spp 0",
        "outside"),
    Row("bench:--replicates-0", _with("bench", "--compare", "--replicates", "0"),
        h.valid_scene, "--replicates 0", "outside"),
    Row("bench:--replicates-1-rounds-1",
        _with("bench", "--compare", "--replicates", "1", "--rounds", "1"), h.valid_scene,
        "--replicates x --rounds", ">= 2"),
    Row("bench:--rounds-99", _with("bench", "--compare", "--rounds", "99"), h.valid_scene,
        "--rounds 99", "outside"),
    Row("bench:--target-relmse-nan", _with("bench", "--compare", "--target-relmse", "nan"),
        h.valid_scene, "--target-relmse nan", "finite"),
    Row("bench:--mitsuba-variant-bogus",
        _with("bench", "--compare", "--mitsuba-variant", "bogus"), h.valid_scene,
        "--mitsuba-variant", "not a Mitsuba variant"),
    Row("bench:--blas-counts-0", _with("bench", "--compare", "--blas-counts", "0"),
        h.valid_scene, "--blas-counts 0", "outside"),
    Row("bench:--alias-sizes-not-WxH", _with("bench", "--compare", "--alias-sizes", "8k"),
        h.valid_scene, "--alias-sizes", "not WIDTHxHEIGHT"),
    Row("bench:--alias-sizes-65536x2", _with("bench", "--compare", "--alias-sizes", "65536x2"),
        h.valid_scene, "--alias-sizes 65536", "outside", size_attack=True),
    Row("bench:--shader-dir-missing",
        lambda s, out: [*SCENE_COMMANDS["bench"](s, out), "--compare", "--shader-dir",
                        str(out / "no-shaders")], h.valid_scene, "no-shaders",
        "--shader-dir is not a folder"),
    Row("bench:--scenes-missing",
        lambda s, out: [*SCENE_COMMANDS["bench"](s, out), "--compare", "--scenes",
                        str(out / "nosuch.json")], h.valid_scene, "nosuch.json",
        "no such scene"),
    # validate, calibrate, mutants
    Row("validate:--alpha-0", _with("validate", "--alpha", "0"), h.valid_scene, "--alpha 0",
        "must be in"),
    Row("validate:--alpha-nan", _with("validate", "--alpha", "nan"), h.valid_scene,
        "--alpha nan", "must be in"),
    Row("validate:--budget-0", _with("validate", "--budget", "0"), h.valid_scene, "--budget 0",
        "must be in"),
    Row("validate:--seed--1", _with("validate", "--seed", "-1"), h.valid_scene, "--seed -1",
        "must be in"),
    Row("validate:--shader-dir-missing",
        lambda s, out: [*SCENE_COMMANDS["validate"](s, out), "--shader-dir",
                        str(out / "no-shaders")], h.valid_scene, "no-shaders",
        "not a shader directory"),
    Row("validate:--shader-checks-unknown",
        _with("validate", "--shader-checks", "chi2_nosuch"), h.valid_scene,
        "--shader-checks", "no shader check or group named chi2_nosuch"),
    Row("validate:--json-under-a-file",
        lambda s, out: ["validate", str(s), "--json", str(out / "blocker" / "v.json")],
        _file_in_place_of_folder, "--json",
        "under the file"),
    Row("validate:--maps-is-a-file",
        lambda s, out: ["validate", str(s), "--maps", str(out / "blocker")],
        _file_in_place_of_folder, "--maps",
        "exists and is not a folder"),
    Row("calibrate:--pairs-1", lambda s, out: ["calibrate", str(s), "--pairs", "1"],
        h.valid_scene, "--pairs 1", "must be in"),
    Row("calibrate:--scale-0", lambda s, out: ["calibrate", str(s), "--scale", "0"],
        h.valid_scene, "--scale 0", "must be in"),
    Row("calibrate:missing-scene", lambda _, out: ["calibrate", str(out / "none.json")],
        _no_input, "none.json", "not found"),
    Row("mutants:--only-unknown", lambda _, out: ["mutants", "--only", "no_such_bug"], _no_input,
        "no_such_bug", "no catalogue entry"),
    Row("mutants:--json-under-a-file",
        lambda _, out: ["mutants", "--only", "shadow_miss_blocks", "--json",
                        str(out / "blocker" / "m.json")], _file_in_place_of_folder, "--json",
        "under the file"),
    # stress
    Row("stress:--only-unknown", lambda _, out: ["stress", "--only", "no_such_case"], _no_input,
        "no_such_case", "no stress case"),
    Row("stress:--alpha-0", lambda _, out: ["stress", "--alpha", "0"], _no_input, "--alpha 0",
        "must be finite"),
    Row("stress:--alpha-nan", lambda _, out: ["stress", "--alpha", "nan"], _no_input,
        "--alpha nan", "must be finite"),
    Row("stress:--json-under-a-file",
        lambda _, out: ["stress", "--only", "env_all_zero", "--json",
                        str(out / "blocker" / "s.json")], _file_in_place_of_folder, "--json",
        "under the file"),
    Row("stress:--out-is-a-file",
        lambda _, out: ["stress", "--only", "env_all_zero", "-o", str(out / "blocker")],
        _file_in_place_of_folder, "--out", "exists and is not a folder"),
    Row("stress:--shader-dir-missing",
        lambda _, out: ["stress", "--shader-dir", str(out / "no-shaders")], _no_input,
        "no-shaders", "--shader-dir is not a folder"),
]

ROWS = _scene_rows() + OPTION_ROWS


# ---- the harness -------------------------------------------------------------------------


@dataclass
class Workspace:
    """tmp_path laid out as the scene folder, an outside folder, the output folder, the
    working directory and the reference cache."""

    root: Path

    @property
    def scenes(self) -> Path:
        return self.root / "in"

    @property
    def out(self) -> Path:
        return self.root / "out"

    @property
    def cwd(self) -> Path:
        return self.root / "cwd"

    @property
    def cache(self) -> Path:
        return self.root / "cache"


@pytest.fixture
def ws(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Workspace:
    w = Workspace(tmp_path)
    for folder in (w.scenes, w.cwd):
        folder.mkdir()
    monkeypatch.chdir(w.cwd)  # default outputs (out/SCENE.exr) land where the snapshot sees them
    monkeypatch.setenv("VPT_CACHE_DIR", str(w.cache))
    return w


def snapshot(root: Path) -> dict[str, tuple[int, int]]:
    """Every path under ``root`` (links not followed) -> (size, mtime_ns); folders count too."""
    out: dict[str, tuple[int, int]] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            st = os.lstat(os.path.join(dirpath, name))
            out[os.path.relpath(os.path.join(dirpath, name), root)] = (st.st_size, st.st_mtime_ns)
    return out


def changes(before: dict[str, tuple[int, int]], after: dict[str, tuple[int, int]]) -> set[str]:
    return {p for p in after.keys() | before.keys() if before.get(p) != after.get(p)}


def run_in_process(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's errors
        code = int(exc.code or 0)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_one_clean_line(code: int, err: str, row: Row) -> None:
    assert code == row.exit_code, f"{row.id}: exit {code}, stderr {err!r}"
    assert "Traceback" not in err, err
    lines = err.splitlines()
    assert len(lines) == 1, f"{row.id}: stderr is not one line: {err!r}"
    assert row.names in lines[0], f"{row.id}: {row.names!r} not in {lines[0]!r}"
    assert row.problem.lower() in lines[0].lower(), f"{row.id}: {row.problem!r} not in {lines[0]!r}"


def _bounded_run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """The command under tracemalloc, with the peak RSS before and after; asserts both bounds."""
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    tracemalloc.start()
    try:
        result = run_in_process(argv, capsys)
        _, traced_peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    rss_growth = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - rss_before
    assert traced_peak < TRACED_PEAK_BOUND, f"traced peak {traced_peak} bytes"
    assert rss_growth < RSS_GROWTH_BOUND, f"peak RSS grew by {rss_growth} bytes"
    return result


@pytest.fixture(scope="module", autouse=True)
def _imported_once() -> None:
    """Import what the commands import lazily, so that import costs stay out of the bounds."""
    importlib.import_module("mitsuba")
    importlib.import_module("reference.ground_truth")
    importlib.import_module("reference.exporter")
    importlib.import_module("vulkan_pt.harness.kernels")
    importlib.import_module("OpenEXR")


@pytest.mark.parametrize("row", ROWS, ids=[r.id for r in ROWS])
def test_hostile_input_is_one_clean_line(row: Row, ws: Workspace, capsys) -> None:
    target = row.make_input(ws.scenes)
    argv = row.argv(target, ws.out)
    before = snapshot(ws.root)
    runner = _bounded_run if row.size_attack else run_in_process
    code, out, err = runner(argv, capsys)
    assert_one_clean_line(code, err, row)
    assert out == ""
    # A refused command writes nothing at all — in particular nothing outside the output folder.
    assert changes(before, snapshot(ws.root)) == set()


def test_the_table_covers_every_command_and_is_large() -> None:
    commands = {r.argv(Path("in/scene.gltf"), Path("out"))[0] for r in ROWS}
    assert commands == {"render", "reference", "export", "chi2", "checks", "bench", "validate",
                        "calibrate", "mutants", "converge", "report", "stress"}
    assert len(SCENE_CASES) + len(ENV_CASES) + len(OPTION_ROWS) >= 40
    assert len({r.id for r in ROWS}) == len(ROWS)


# ---- the same, through a real process: no traceback, the exit code, one line ---------------

SUBPROCESS_IDS = [
    "render:malformed-json",
    "render:data-uri-over-limit",
    "export:buffer-uri-percent-encoded",
    "reference:accessor-count-2^31",
    "bench:texture-65536x1",
    "render:16384x16384",
    "render:--spp-not-a-number",
    "reference:--replicates-1",
    "chi2:--samples-0",
    "render:newline-in-file-name",
]


@pytest.mark.parametrize("row_id", SUBPROCESS_IDS)
def test_hostile_input_in_a_process(row_id: str, ws: Workspace) -> None:
    row = next(r for r in ROWS if r.id == row_id)
    argv = row.argv(row.make_input(ws.scenes), ws.out)
    before = snapshot(ws.root)
    proc = subprocess.run(
        [sys.executable, "-m", "oracle.cli.main", *argv],
        cwd=ws.cwd,
        env={**os.environ, "VPT_CACHE_DIR": str(ws.cache), "PYTHONWARNINGS": "default"},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert_one_clean_line(proc.returncode, proc.stderr, row)
    assert proc.stdout == ""
    assert changes(before, snapshot(ws.root)) == set()


# ---- machines that cannot run a command: exit code 3, kept apart -----------------------------


def _no_vulkan(monkeypatch: pytest.MonkeyPatch) -> None:
    from vulkan_pt import _core

    def no_device(device: str, validation: bool) -> None:
        raise RuntimeError("no Vulkan device with ray tracing")

    monkeypatch.setattr(_core, "Context", no_device)


def _no_mitsuba(monkeypatch: pytest.MonkeyPatch) -> None:
    import oracle.cli.common as common

    real = importlib.import_module

    def import_module(name: str, *args: object) -> object:
        if name.split(".")[0] == "mitsuba":
            raise ImportError(f"No module named {name!r}")
        return real(name, *args)

    monkeypatch.setattr(common.importlib, "import_module", import_module)


CANNOT_RUN = [
    ("bench-without-device", _no_vulkan, _with("bench", "--device", "gpu"), "vpt bench:",
     "cannot open Vulkan device 'gpu'"),
    ("chi2-without-lavapipe", _no_vulkan,
     lambda _, out: ["chi2", "--lobe", "diffuse", "--theta", "0", "--samples", "10000"],
     "vpt chi2:", "cannot open Vulkan device 'lavapipe'"),
    ("export-without-mitsuba", _no_mitsuba, SCENE_COMMANDS["export"], "vpt export",
     "needs the Python package 'mitsuba'"),
    ("reference-without-mitsuba", _no_mitsuba, SCENE_COMMANDS["reference"], "vpt reference",
     "needs the Python package 'mitsuba'"),
]


@pytest.mark.parametrize("case", CANNOT_RUN, ids=[c[0] for c in CANNOT_RUN])
def test_a_machine_that_cannot_run_it_exits_3(case, ws: Workspace, capsys, monkeypatch) -> None:
    row_id, disable, argv, names, problem = case
    scene = h.valid_scene(ws.scenes)
    disable(monkeypatch)
    before = snapshot(ws.root)
    code, out, err = run_in_process(argv(scene, ws.out), capsys)
    assert_one_clean_line(code, err, Row(row_id, argv, h.valid_scene, names, problem, exit_code=3))
    assert out == ""
    assert changes(before, snapshot(ws.root)) == set()


def test_argparse_errors_name_the_option_once(capsys) -> None:
    """The one-line parser error keeps argparse's wording (and says where help is)."""
    code, _, err = run_in_process(["render"], capsys)
    assert code == 2 and err.strip().endswith("(see vpt render --help)")
    assert "the following arguments are required: scene" in err and len(err.splitlines()) == 1


def test_gltf_builder_scene_is_valid(ws: Workspace) -> None:
    """The base every maker breaks loads cleanly, so each row fails for its own reason."""
    from scenes import load_scene

    scene, _ = load_scene(h.valid_scene(ws.scenes, texture=True))
    assert scene.triangle_count == 1 and len(scene.textures) == 1
    assert math.isclose(scene.camera.yfov, 0.8)
