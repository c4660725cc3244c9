"""Accessors: typed views of buffer data, bounds checked before anything is allocated, with
sparse substitution, normalized integers and the attribute formats glTF (and
KHR_mesh_quantization) allow."""

from __future__ import annotations

from typing import Any

import numpy as np

from scenes.gltf.limits import MAX_TRIANGLES, MAX_ZERO_ACCESSOR_BYTES
from scenes.gltf.reader import GltfReader

_COMPONENT_DTYPES = {
    5120: np.dtype("<i1"),
    5121: np.dtype("<u1"),
    5122: np.dtype("<i2"),
    5123: np.dtype("<u2"),
    5125: np.dtype("<u4"),
    5126: np.dtype("<f4"),
}
# Normalized integers map to [0, 1] (unsigned) or [-1, 1] (signed, max(c / MAX, -1)).
_NORMALIZE_DIVISOR = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0, 5125: 4294967295.0}
_TYPE_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
_COMPONENT_NAMES = {
    5120: "byte",
    5121: "unsigned byte",
    5122: "short",
    5123: "unsigned short",
    5125: "unsigned int",
    5126: "float",
}
# The (componentType, normalized) pairs each attribute may use: glTF 2.0 core, and what
# KHR_mesh_quantization adds. Integer texture coordinates and colours must be normalized in core.
_F, _UN = (5126, False), ((5121, True), (5123, True))
_ATTRIBUTE_COMPONENTS: dict[str, frozenset[tuple[int, bool]]] = {
    "POSITION": frozenset({_F}),
    "NORMAL": frozenset({_F}),
    "TANGENT": frozenset({_F}),
    "TEXCOORD_0": frozenset({_F, *_UN}),
    "TEXCOORD_1": frozenset({_F, *_UN}),
    "COLOR_0": frozenset({_F, *_UN}),
}
_QUANTIZED_EXTRA: dict[str, frozenset[tuple[int, bool]]] = {
    "POSITION": frozenset((c, n) for c in (5120, 5121, 5122, 5123) for n in (False, True)),
    "NORMAL": frozenset({(5120, True), (5122, True)}),
    "TANGENT": frozenset({(5120, True), (5122, True)}),
    "TEXCOORD_0": frozenset({(5120, False), (5120, True), (5121, False), (5122, False),
                             (5122, True), (5123, False)}),
}
_QUANTIZED_EXTRA["TEXCOORD_1"] = _QUANTIZED_EXTRA["TEXCOORD_0"]


class AccessorReader(GltfReader):
    """Accessors decoded to float32 (or uint32 indices), bounds checked first."""

    def _accessor(
        self,
        index: Any,
        what: str,
        ncomp: int | tuple[int, ...],
        attribute: str | None = None,
        index_buffer: bool = False,
    ) -> np.ndarray:
        """Decode accessor ``index`` to (count, ncomp) float32, or uint32 for an index buffer.

        Sizes are checked against the header (count, offsets, stride, the buffer's length) before
        anything is allocated, so an absurd count costs nothing.
        """
        acc = self._item("accessors", index, what)
        where = f"{what} (accessor {index})"
        ctype = acc.get("componentType")
        if ctype not in _COMPONENT_DTYPES:
            raise self._error(f"{where}: unknown componentType {ctype}")
        comps = _TYPE_COMPONENTS.get(acc.get("type"))
        wanted = (ncomp,) if isinstance(ncomp, int) else ncomp
        if comps not in wanted:
            expected = " or ".join(str(n) for n in wanted)
            raise self._error(
                f"{where}: type {acc.get('type')!r}, expected {expected} component(s)")
        count = acc.get("count")
        if not isinstance(count, int) or count < 0:
            raise self._error(f"{where}: bad count {count!r}")
        if count > 3 * MAX_TRIANGLES:
            raise self._error(f"{where}: absurd count {count} (limit {3 * MAX_TRIANGLES})")
        dtype = _COMPONENT_DTYPES[ctype]
        if index_buffer and ctype not in (5121, 5123, 5125):
            raise self._error(f"{where}: indices must be unsigned byte, short or int")
        self._check_attribute_components(acc, ctype, attribute, where)
        elem = dtype.itemsize * comps

        if "bufferView" not in acc:
            if count * elem > MAX_ZERO_ACCESSOR_BYTES:
                raise self._error(
                    f"{where}: {count} elements without a bufferView (all zeros) would take "
                    f"{count * elem} bytes, limit {MAX_ZERO_ACCESSOR_BYTES}"
                )
            raw = np.zeros((count, comps), dtype=dtype)  # spec: no bufferView means zeros
        else:
            raw = self._view_array(acc["bufferView"], acc.get("byteOffset", 0), count, comps,
                                   dtype, where)
        if "sparse" in acc:
            self._apply_sparse(raw, acc["sparse"], dtype, where)
        if index_buffer:
            return raw.astype(np.uint32)
        if acc.get("normalized", False) and ctype in _NORMALIZE_DIVISOR:
            values = raw.astype(np.float64) / _NORMALIZE_DIVISOR[ctype]
            return np.maximum(values, -1.0).astype(np.float32)
        return raw.astype(np.float32)

    def _view_array(self, view_index: Any, byte_offset: Any, count: int, comps: int,
                    dtype: np.dtype, where: str, strided: bool = True) -> np.ndarray:
        """``count`` elements of ``comps`` components from a buffer view, bounds checked first.
        Sparse indices and values are tightly packed (``strided`` False ignores byteStride)."""
        elem = dtype.itemsize * comps
        view = self._item("bufferViews", view_index, where)
        data = self._buffer(view.get("buffer"), f"bufferView {view_index}")
        view_offset = int(view.get("byteOffset", 0))
        view_length = int(view.get("byteLength", -1))
        if view_offset < 0 or view_length < 0 or view_offset + view_length > len(data):
            raise self._error(
                f"bufferView {view_index}: bytes [{view_offset}, {view_offset + view_length})"
                f" out of range of buffer {view.get('buffer')} ({len(data)} bytes)"
            )
        if "byteStride" in view:
            declared = view["byteStride"]
            valid = isinstance(declared, int) and 4 <= declared <= 252 and declared % 4 == 0
            if not valid:
                raise self._error(
                    f"bufferView {view_index}: byteStride {declared!r} must be a multiple "
                    "of 4 in [4, 252]"
                )
        stride = (int(view.get("byteStride", 0)) if strided else 0) or elem
        if stride < elem:
            raise self._error(
                f"bufferView {view_index}: byteStride {stride} < element size {elem} of "
                f"{where}: consecutive elements would overlap"
            )
        offset = int(byte_offset)
        needed = offset + stride * (count - 1) + elem if count else 0
        if offset < 0 or needed > view_length:
            raise self._error(
                f"{where}: {count} elements need {needed} bytes, bufferView {view_index} "
                f"has {view_length}"
            )
        if offset % dtype.itemsize or (view_offset + offset) % dtype.itemsize:
            raise self._error(f"{where}: byteOffset {offset} is not a multiple of the "
                              f"component size {dtype.itemsize}")
        return np.ndarray(
            shape=(count, comps),
            dtype=dtype,
            buffer=data,
            offset=view_offset + offset,
            strides=(stride, dtype.itemsize),
        ).copy()

    def _apply_sparse(self, raw: np.ndarray, sparse: Any, dtype: np.dtype, where: str) -> None:
        """Substitute the sparse values into ``raw`` (the base: a view's data or zeros)."""
        where = f"{where} sparse"
        if not isinstance(sparse, dict):
            raise self._error(f"{where}: must be an object")
        n = sparse.get("count")
        if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= len(raw):
            raise self._error(f"{where}: count {n!r} must be in [1, {len(raw)}]")
        idx, vals = sparse.get("indices"), sparse.get("values")
        if not isinstance(idx, dict) or not isinstance(vals, dict):
            raise self._error(f"{where}: needs indices and values objects")
        ictype = idx.get("componentType")
        if ictype not in (5121, 5123, 5125):
            raise self._error(f"{where}: indices componentType {ictype!r} must be unsigned byte, "
                              "short or int")
        indices = self._view_array(idx.get("bufferView"), idx.get("byteOffset", 0), n, 1,
                                   _COMPONENT_DTYPES[ictype], f"{where} indices",
                                   strided=False)[:, 0].astype(np.int64)
        if np.any(np.diff(indices) <= 0):
            raise self._error(f"{where}: indices are not strictly increasing")
        if indices[-1] >= len(raw):
            raise self._error(f"{where}: index {int(indices[-1])} out of range "
                              f"({len(raw)} elements)")
        raw[indices] = self._view_array(vals.get("bufferView"), vals.get("byteOffset", 0), n,
                                        raw.shape[1], dtype, f"{where} values", strided=False)

    def _check_attribute_components(
        self, acc: dict[str, Any], ctype: int, attribute: str | None, where: str
    ) -> None:
        allowed = _ATTRIBUTE_COMPONENTS.get(attribute or "")
        if allowed is None:
            return
        if "KHR_mesh_quantization" in self.doc.get("extensionsUsed", []):
            allowed = allowed | _QUANTIZED_EXTRA.get(attribute or "", frozenset())
        normalized = bool(acc.get("normalized", False)) and ctype != 5126
        if ctype not in {c for c, _ in allowed}:
            names = ", ".join(_COMPONENT_NAMES[c] for c in sorted({c for c, _ in allowed}))
            raise self._error(
                f"{where}: componentType {ctype} ({_COMPONENT_NAMES[ctype]}) not allowed for "
                f"{attribute} (allowed: {names})"
            )
        if (ctype, normalized) not in allowed:
            state = "normalized" if not normalized else "not normalized"
            raise self._error(f"{where}: integer {attribute} must be {state}")
