"""Images and textures: PNG / JPEG bytes (a file, a data: URI or a buffer view) decoded to RGBA8
with their size checked from the header first, and each texture's sampler wrap modes."""

from __future__ import annotations

import struct
import warnings
from io import BytesIO
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, UnidentifiedImageError

from scenes.errors import InputError
from scenes.gltf.limits import MAX_TEXTURE_PIXELS, MAX_TEXTURE_SIDE
from scenes.gltf.reader import GltfReader
from scenes.model import (
    Texture,
)

_WRAP_MODES = {10497, 33071, 33648}


class ImageReader(GltfReader):
    """Textures: their image, decoded, and their sampler."""

    def _load_texture(self, index: Any, srgb: bool, label: str) -> Texture:
        tex = self._item("textures", index, label)
        if "source" not in tex:
            raise self._error(f"texture {index}: no source image (or only an extension's)")
        image_index = tex["source"]
        image = self._item("images", image_index, f"texture {index}")
        what = f"image {image_index}"
        if "uri" in image:
            data, source = self._read_uri(image["uri"], what)
        elif "bufferView" in image:
            view_index = image["bufferView"]
            view = self._item("bufferViews", view_index, what)
            buf = self._buffer(view.get("buffer"), f"bufferView {view_index}")
            start = int(view.get("byteOffset", 0))
            end = start + int(view.get("byteLength", 0))
            if start < 0 or end > len(buf):
                raise self._error(f"{what}: bufferView {view_index} out of range of its buffer")
            data = buf[start:end]
            source = self.path
        else:
            raise self._error(f"{what}: neither uri nor bufferView")
        wrap_s = wrap_t = 10497
        if "sampler" in tex:
            sampler = self._item("samplers", tex["sampler"], f"texture {index}")
            if sampler.get("magFilter") == 9728:
                self._warn(f"sampler {tex['sampler']}: magFilter NEAREST ignored; textures are "
                           "filtered bilinearly (magnified texels look smooth, not blocky)")
            wrap_s = sampler.get("wrapS", 10497)
            wrap_t = sampler.get("wrapT", 10497)
            if wrap_s not in _WRAP_MODES or wrap_t not in _WRAP_MODES:
                raise self._error(f"sampler {tex['sampler']}: unknown wrap mode {wrap_s}/{wrap_t}")
        name = tex.get("name") or image.get("name") or image.get("uri", f"texture{index}")
        if str(name).startswith("data:"):
            name = f"texture{index}"
        return Texture(
            name=str(name),
            pixels=_decode_image(data, source, what),
            srgb=srgb,
            source=source,
            wrap_s=wrap_s,
            wrap_t=wrap_t,
        )


def _decode_image(data: bytes, source: Path, what: str) -> np.ndarray:
    """PNG/JPEG bytes -> (H, W, 4) uint8, top row first (pillow's order, glTF's too).

    The size comes from the header (pillow opens lazily) and is checked before decoding.
    """
    png_size = _png_header_size(data)
    if png_size is not None:  # before pillow, which refuses some sizes with vaguer messages
        _check_texture_size(*png_size, source, what)
    try:
        with warnings.catch_warnings():
            # Our own limit is below pillow's; its warning would be a second line on stderr.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            img = Image.open(BytesIO(data))
        with img:
            width, height = img.size
            _check_texture_size(width, height, source, what)
            if img.format not in ("PNG", "JPEG"):
                raise InputError(source, f"{what}: image format {img.format} unsupported")
            if img.mode.startswith("I;16") or img.mode == "I":
                # 16-bit greyscale PNG: pillow's convert() would clip, so rescale ourselves.
                grey = (np.asarray(img, dtype=np.uint32) >> 8).astype(np.uint8)
                rgba = np.empty((*grey.shape, 4), dtype=np.uint8)
                rgba[..., :3] = grey[..., None]
                rgba[..., 3] = 255
                return rgba
            return np.ascontiguousarray(np.asarray(img.convert("RGBA"), dtype=np.uint8))
    except InputError:
        raise
    except Image.DecompressionBombError as exc:  # pillow's own limit, from the header too
        raise InputError(
            source, f"{what}: texture has more than {MAX_TEXTURE_PIXELS} texels ({exc})"
        ) from exc
    except UnidentifiedImageError as exc:  # its message names a BytesIO, not the file
        raise InputError(source, f"{what}: cannot decode image (not a PNG or JPEG)") from exc
    except (OSError, ValueError) as exc:
        raise InputError(source, f"{what}: cannot decode image ({exc})") from exc


def _png_header_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) from a PNG's IHDR chunk (always first, at a fixed offset), else None."""
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR" or len(data) < 24:
        return None
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def _check_texture_size(width: int, height: int, source: Path, what: str) -> None:
    if width < 1 or height < 1:
        raise InputError(source, f"{what}: {width}x{height} texture is empty")
    if width > MAX_TEXTURE_SIDE or height > MAX_TEXTURE_SIDE:
        raise InputError(
            source,
            f"{what}: {width}x{height} texture exceeds {MAX_TEXTURE_SIDE}x{MAX_TEXTURE_SIDE}",
        )
    if width * height > MAX_TEXTURE_PIXELS:
        raise InputError(
            source, f"{what}: {width}x{height} texture has more than {MAX_TEXTURE_PIXELS} texels"
        )
