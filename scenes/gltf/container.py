"""The document: a .gltf file or a GLB container (its JSON and binary chunks), its asset version
and its extensions."""

from __future__ import annotations

import json
import struct
from typing import Any

from scenes.gltf.limits import MAX_JSON_BYTES, SUPPORTED_EXTENSIONS
from scenes.gltf.reader import GltfReader
from scenes.gltf_features import extension_effect

_GLB_MAGIC = 0x46546C67  # "glTF"
_CHUNK_JSON = 0x4E4F534A
_CHUNK_BIN = 0x004E4942


class ContainerReader(GltfReader):
    """The document: JSON or GLB chunks, asset version, extensions."""

    def _read_document(self) -> dict[str, Any]:
        is_glb = self.path.suffix.lower() == ".glb"
        size = self.path.stat().st_size
        if not is_glb and size > MAX_JSON_BYTES:
            raise self._error(f"{size}-byte glTF JSON exceeds the limit of {MAX_JSON_BYTES} bytes")
        data = self.path.read_bytes()
        if is_glb or data[:4] == b"glTF":
            json_bytes = self._split_glb(data)
        else:
            json_bytes = data
        if len(json_bytes) > MAX_JSON_BYTES:
            raise self._error(
                f"{len(json_bytes)}-byte JSON chunk exceeds the limit of {MAX_JSON_BYTES} bytes"
            )
        try:
            doc = json.loads(json_bytes.decode("utf-8-sig"))
        except UnicodeDecodeError as exc:
            raise self._error(f"malformed JSON: not UTF-8 ({exc})") from exc
        except json.JSONDecodeError as exc:
            raise self._error(
                f"malformed JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
            ) from exc
        except RecursionError as exc:
            raise self._error("malformed JSON: nested too deeply") from exc
        if not isinstance(doc, dict):
            raise self._error("malformed glTF: the top level is not a JSON object")
        return doc

    def _split_glb(self, data: bytes) -> bytes:
        if len(data) < 20:
            raise self._error("truncated GLB: shorter than its 12-byte header and one chunk")
        magic, version, length = struct.unpack_from("<III", data, 0)
        if magic != _GLB_MAGIC:
            raise self._error("not a GLB file (bad magic)")
        if version != 2:
            raise self._error(f"GLB container version {version} unsupported (need 2)")
        if length > len(data):
            raise self._error(f"truncated GLB: header says {length} bytes, file has {len(data)}")
        json_chunk: bytes | None = None
        offset = 12
        index = 0
        while offset + 8 <= length:
            chunk_len, chunk_type = struct.unpack_from("<II", data, offset)
            start, end = offset + 8, offset + 8 + chunk_len
            if end > length:
                raise self._error(f"truncated GLB: chunk {index} runs past the end of the file")
            if index == 0:
                if chunk_type != _CHUNK_JSON:
                    raise self._error("malformed GLB: the first chunk is not JSON")
                json_chunk = data[start:end]
            elif index == 1 and chunk_type == _CHUNK_BIN:
                self.glb_bin = data[start:end]
            offset = end + (-chunk_len % 4)  # chunks are 4-byte aligned
            index += 1
        if json_chunk is None:
            raise self._error("malformed GLB: no JSON chunk")
        return json_chunk.rstrip(b" \x00")

    def _check_asset(self) -> None:
        asset = self.doc.get("asset")
        if not isinstance(asset, dict) or "version" not in asset:
            raise self._error("malformed glTF: missing asset.version")
        version = str(asset["version"])
        if not version.startswith("2."):
            raise self._error(f"glTF version {version} unsupported (need 2.x)")

    def _check_extensions(self) -> None:
        required = list(self.doc.get("extensionsRequired", []))
        bad = sorted(set(required) - SUPPORTED_EXTENSIONS)
        if bad:
            raise self._error(f"required extension(s) unsupported: {', '.join(bad)}")
        used = sorted(set(self.doc.get("extensionsUsed", [])) - SUPPORTED_EXTENSIONS)
        if used:
            effects = "; ".join(f"{e}: {extension_effect(e)}" for e in used)
            self._warn(f"ignoring unsupported extension(s) {', '.join(used)} (the image has "
                       f"{effects})")
        if self.doc.get("animations"):
            self._warn(f"{len(self.doc['animations'])} animation(s) ignored: the scene is drawn "
                       "in its rest pose")
