"""glTF buffer and image URIs: base64 data URIs up to a size limit, and relative file references
that must stay inside the scene's folder (no ``../``, no absolute paths, encoded or not)."""

from __future__ import annotations

import base64
import os
from pathlib import Path
from urllib.parse import unquote

from scenes.errors import InputError

# Decoded bytes of one data: URI. Embedded payloads are for small buffers and textures: base64
# costs 4/3 and the JSON parser holds the whole string, so anything larger belongs in a file.
MAX_DATA_URI_BYTES = 16 << 20


def is_data_uri(uri: str) -> bool:
    return uri.startswith("data:")


def decode_data_uri(uri: str, gltf: Path, what: str) -> bytes:
    """The payload of a base64 data: URI, refused from its length before decoding."""
    header, _, payload = uri.partition(",")
    if not header.endswith(";base64"):
        raise InputError(gltf, f"{what}: only base64 data: URIs are supported")
    decoded_size = len(payload) // 4 * 3
    if decoded_size > MAX_DATA_URI_BYTES:
        raise InputError(
            gltf,
            f"{what}: data: URI of about {decoded_size} bytes exceeds the limit of "
            f"{MAX_DATA_URI_BYTES} bytes (put it in a separate file)",
        )
    try:
        return base64.b64decode(payload, validate=True)
    except ValueError as exc:  # binascii.Error
        raise InputError(gltf, f"{what}: bad base64 in data: URI ({exc})") from exc


def resolve_file_uri(uri: str, gltf: Path, what: str) -> Path:
    """The file a relative URI names, which must lie inside the glTF file's folder.

    The URI is percent-decoded first (``%2e%2e%2f`` is ``../``) and symbolic links are followed,
    so neither an encoded escape nor a link inside the folder reaches files outside it.
    """
    if "://" in uri:
        raise InputError(gltf, f"{what}: remote URI {uri!r} unsupported")
    decoded = unquote(uri)
    if "\x00" in decoded:
        raise InputError(gltf, f"{what}: URI {uri!r} contains a NUL character")
    folder = gltf.parent.resolve()
    if os.path.isabs(decoded):
        raise InputError(gltf, f"{what}: absolute URI {uri!r} refused (relative to {folder} only)")
    try:
        file = (folder / decoded).resolve()
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop
        raise InputError(gltf, f"{what}: cannot resolve URI {uri!r} ({exc})") from exc
    if not file.is_relative_to(folder):
        raise InputError(gltf, f"{what}: URI {uri!r} points outside the scene folder {folder}")
    return file
