"""Malformed and adversarial inputs, written procedurally into a test's folder: a valid glTF
from scenes/gltf_builder.py, then broken by editing its JSON or replacing one of its files; PNG,
GLB and Radiance files are put together byte by byte so that their headers can lie.

Every maker takes the scene folder (its parent holds ``outside/`` for escape attempts) and
returns the path the command line names."""

from __future__ import annotations

import io
import json
import os
import struct
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from oracle.imageio import write_exr
from scenes.gltf_builder import GltfBuilder, MaterialSpec
from scenes.gltf_loader import MAX_JSON_BYTES
from scenes.gltf_uri import MAX_DATA_URI_BYTES

SCENE = "scene"  # every valid scene is SCENE.gltf + SCENE.bin (+ SCENE_albedo.png)
TRIANGLE = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], dtype=np.float32)
NORMALS = np.tile(np.float32([0, 0, 1]), (3, 1))
UVS = np.array([[0, 1], [1, 1], [0.5, 0]], dtype=np.float32)

Doc = dict[str, Any]


# ---- valid scenes and JSON edits ---------------------------------------------------------------


def valid_scene(
    folder: Path,
    positions: np.ndarray = TRIANGLE,
    normals: np.ndarray = NORMALS,
    texture: bool = False,
) -> Path:
    """One triangle, its normals and uvs, a camera at z = 2 and a sun (so that no notice about a
    missing light precedes the one-line error); a 2x2 base colour PNG if asked."""
    b = GltfBuilder()
    spec = MaterialSpec("grey", base_color=(0.5, 0.5, 0.5, 1.0))
    if texture:
        spec.base_color_texture = b.add_texture("albedo", np.full((2, 2, 3), 128, np.uint8))
    mesh = b.add_mesh("tri", positions, [0, 1, 2], b.add_material(spec), normals=normals, uvs=UVS)
    b.add_node("tri", mesh=mesh)
    b.add_node("camera", camera=b.add_camera(0.8, 1.0), translation=(0.0, 0.0, 2.0))
    b.add_node("sun", light=b.add_directional_light("sun"))
    b.write(folder, SCENE)
    return folder / f"{SCENE}.gltf"


def edited(edit: Callable[[Doc], None], texture: bool = False) -> Callable[[Path], Path]:
    """A maker: the valid scene with ``edit`` applied to its JSON."""

    def make(folder: Path) -> Path:
        path = valid_scene(folder, texture=texture)
        doc = json.loads(path.read_text())
        edit(doc)
        path.write_text(json.dumps(doc))
        return path

    return make


def primitive(doc: Doc) -> Doc:
    return doc["meshes"][0]["primitives"][0]


def accessor(doc: Doc, attribute: str) -> Doc:
    """The accessor of ``attribute`` (or "indices") of the only primitive."""
    prim = primitive(doc)
    index = prim["indices"] if attribute == "indices" else prim["attributes"][attribute]
    return doc["accessors"][index]


def view_of(doc: Doc, attribute: str) -> Doc:
    return doc["bufferViews"][accessor(doc, attribute)["bufferView"]]


def setting(target: Callable[[Doc], Doc], **values: Any) -> Callable[[Doc], None]:
    """An edit that sets ``values`` on the object ``target`` picks out of the document."""
    return lambda doc: target(doc).update(values)


def raw_file(name: str, content: bytes | str) -> Callable[[Path], Path]:
    """A maker: one file with exactly ``content``."""

    def make(folder: Path) -> Path:
        path = folder / name
        if isinstance(content, str):
            path.write_text(content)
        else:
            path.write_bytes(content)
        return path

    return make


def folder_named(name: str) -> Callable[[Path], Path]:
    """A maker: a folder where the command expects a file."""

    def make(folder: Path) -> Path:
        (folder / name).mkdir()
        return folder / name

    return make


# ---- files outside the scene folder --------------------------------------------------------


def outside_copy_of_bin(folder: Path) -> Path:
    """The scene's .bin, copied to ``../outside/``: an escaping URI would load a valid buffer."""
    outside = folder.parent / "outside"
    outside.mkdir(exist_ok=True)
    target = outside / f"{SCENE}.bin"
    target.write_bytes((folder / f"{SCENE}.bin").read_bytes())
    return target


def buffer_uri(uri_of: Callable[[Path], str]) -> Callable[[Path], Path]:
    """A maker: the valid scene whose buffer URI is ``uri_of(copy outside the folder)``."""

    def make(folder: Path) -> Path:
        path = valid_scene(folder)
        target = outside_copy_of_bin(folder)
        doc = json.loads(path.read_text())
        doc["buffers"][0]["uri"] = uri_of(target)
        path.write_text(json.dumps(doc))
        return path

    return make


def symlinked_buffer(folder: Path) -> Path:
    """The buffer is a symbolic link inside the folder pointing outside it."""
    path = valid_scene(folder)
    target = outside_copy_of_bin(folder)
    (folder / f"{SCENE}.bin").unlink()
    os.symlink(target, folder / f"{SCENE}.bin")
    return path


def image_uri_outside(folder: Path) -> Path:
    path = valid_scene(folder, texture=True)
    outside = folder.parent / "outside"
    outside.mkdir(exist_ok=True)
    (outside / "albedo.png").write_bytes((folder / f"{SCENE}_albedo.png").read_bytes())
    doc = json.loads(path.read_text())
    doc["images"][0]["uri"] = "..%2Foutside%2Falbedo.png"
    path.write_text(json.dumps(doc))
    return path


# ---- oversized and broken payloads ----------------------------------------------------------


def data_uri_over_limit(folder: Path) -> Path:
    """A base64 buffer four bytes over the data: URI limit (about 22 MB of JSON)."""
    payload = "A" * ((MAX_DATA_URI_BYTES + 4) // 3 * 4)

    def edit(doc: Doc) -> None:
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + payload

    return edited(edit)(folder)


def json_over_limit(folder: Path) -> Path:
    """A .gltf one byte over the JSON limit, as a sparse file: the size alone must refuse it."""
    path = folder / "huge.gltf"
    with path.open("wb") as f:
        f.write(b'{"asset": {"version": "2.0"}}')
        f.truncate(MAX_JSON_BYTES + 1)
    return path


def missing_file(name: str, texture: bool = False) -> Callable[[Path], Path]:
    """A maker: the valid scene without one of its files."""

    def make(folder: Path) -> Path:
        path = valid_scene(folder, texture=texture)
        (folder / name).unlink()
        return path

    return make


def with_texture_bytes(content: bytes) -> Callable[[Path], Path]:
    """A maker: the textured scene whose PNG is replaced by ``content``."""

    def make(folder: Path) -> Path:
        path = valid_scene(folder, texture=True)
        (folder / f"{SCENE}_albedo.png").write_bytes(content)
        return path

    return make


def png_bytes(width: int, height: int, rows: bytes | None = None) -> bytes:
    """An 8-bit RGBA PNG whose header claims ``width`` x ``height``; ``rows`` (filtered scanline
    bytes) default to black, b"" gives a header with no pixels behind it."""

    def chunk(tag: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(tag + data)
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", crc)

    if rows is None:
        rows = (b"\0" * (1 + 4 * width)) * height
    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(rows))
        + chunk(b"IEND", b"")
    )


def truncated_png() -> bytes:
    """A valid 64x64 PNG cut in the middle of its pixel data (random, so it does not compress)."""
    rows = b"".join(
        b"\0" + np.random.default_rng(1).integers(0, 255, 256, dtype=np.uint8).tobytes()
        for _ in range(64)
    )
    full = png_bytes(64, 64, rows)
    return full[: len(full) // 2]


def gif_bytes() -> bytes:
    """A valid 2x2 GIF: an image format glTF does not allow."""
    buffer = io.BytesIO()
    Image.new("RGB", (2, 2)).save(buffer, format="GIF")
    return buffer.getvalue()


def with_positions(positions: np.ndarray) -> Callable[[Path], Path]:
    return lambda folder: valid_scene(folder, positions=positions)


def with_normals(normals: np.ndarray) -> Callable[[Path], Path]:
    return lambda folder: valid_scene(folder, normals=normals)


# ---- GLB containers ---------------------------------------------------------------------------


def glb(doc: Doc, binary: bytes, declared_length: int | None = None, json_chunk: int | None = None
        ) -> bytes:
    """A GLB container; ``declared_length`` / ``json_chunk`` override the header's lengths."""
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    body = struct.pack("<II", json_chunk if json_chunk is not None else len(js), 0x4E4F534A) + js
    body += struct.pack("<II", len(binary), 0x004E4942) + binary
    length = declared_length if declared_length is not None else 12 + len(body)
    return struct.pack("<III", 0x46546C67, 2, length) + body


def glb_file(**overrides: int) -> Callable[[Path], Path]:
    """A maker: the valid scene repacked as ``scene.glb`` with lying header fields."""

    def make(folder: Path) -> Path:
        gltf = valid_scene(folder)
        doc = json.loads(gltf.read_text())
        binary = (folder / f"{SCENE}.bin").read_bytes()
        del doc["buffers"][0]["uri"]
        path = folder / f"{SCENE}.glb"
        path.write_bytes(glb(doc, binary, **overrides))
        return path

    return make


def bad_magic_glb(folder: Path) -> Path:
    path = glb_file()(folder)
    data = bytearray(path.read_bytes())
    data[:4] = b"gLTF"
    path.write_bytes(bytes(data))
    return path


def truncated_glb(folder: Path) -> Path:
    path = glb_file()(folder)
    path.write_bytes(path.read_bytes()[:40])
    return path


# ---- manifests --------------------------------------------------------------------------------


def manifest(**fields: Any) -> Callable[[Path], Path]:
    """A maker: a manifest beside the valid scene with ``fields`` over the defaults."""

    def make(folder: Path) -> Path:
        valid_scene(folder)
        path = folder / "scene.json"
        path.write_text(json.dumps({"name": "hostile", "gltf": f"{SCENE}.gltf", **fields}))
        return path

    return make


# ---- environment maps ------------------------------------------------------------------------


def env_exr(pixels: np.ndarray, name: str = "env.exr") -> Callable[[Path], Path]:
    """A maker: the valid scene and an EXR env map with ``pixels``; returns the env map."""

    def make(folder: Path) -> Path:
        valid_scene(folder)
        write_exr(folder / name, pixels)
        return folder / name

    return make


def env_file(name: str, content: bytes) -> Callable[[Path], Path]:
    """A maker: the valid scene and an env map file of exactly ``content``."""

    def make(folder: Path) -> Path:
        valid_scene(folder)
        (folder / name).write_bytes(content)
        return folder / name

    return make


def hdr_header(width: int, height: int, pixels: bytes = b"") -> bytes:
    """A Radiance RGBE file claiming ``width`` x ``height``, with ``pixels`` behind it."""
    return b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {height} +X {width}\n".encode() + pixels


def env_pixels(value: float, at: tuple[int, int, int] | None = None) -> np.ndarray:
    """An 8x16 env map of ones, with ``value`` at ``at`` (every texel if None)."""
    pixels = np.ones((8, 16, 3), dtype=np.float32)
    if at is None:
        pixels[:] = value
    else:
        pixels[at] = value
    return pixels
