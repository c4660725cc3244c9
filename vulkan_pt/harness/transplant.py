"""Cuts the MIS-relevant code out of the ray-tracing stage files, verbatim, for a compute kernel.

The closest-hit's env NEE block and BRDF continuation and the miss shader's body cannot be
included by a compute shader (they live in ``main`` of ray-tracing stages), yet they are where
the pdfs meet the power heuristic. Rather than re-typing them in a test kernel, which could be
right while the stage is wrong, this module extracts them as text and wraps each in a function;
``kernels/shading_mis.comp`` supplies shims for the payload, the surface and the random numbers.
Extraction is by unique markers; when a stage changes so that a marker is missing or repeated,
:class:`TransplantError` says which, instead of silently testing something else.
"""

from __future__ import annotations

import re
from pathlib import Path

# Where the pieces start. Each must occur exactly once in its stage file.
NEE_MARKER = "if (ENV_NEE) {"
CONTINUATION_MARKER = "BrdfSample bs = brdf_sample("
DIRECTION_VALID_MARKER = "bool direction_valid("
MISS_MAIN_MARKER = "void main() {"
# Ray-tracing built-ins the transplanted code may read, and the kernel globals replacing them.
BUILTINS = {"gl_WorldRayDirectionEXT": "g_ray_dir"}
_DIM_LINE = re.compile(r"^(const uint (DIMS_PER_VERTEX|DIM_\w+) = .*;|uint vertex_dim\(.*\}.*)$",
                       re.MULTILINE)


class TransplantError(RuntimeError):
    pass


def _unique(src: str, marker: str, where: str) -> int:
    count = src.count(marker)
    if count != 1:
        raise TransplantError(f"{where}: expected {marker!r} exactly once, found {count}")
    return src.index(marker)


def _matching_brace(src: str, open_at: int, where: str) -> int:
    """Index of the '}' closing the '{' at ``open_at`` (GLSL here has no braces in strings)."""
    depth = 0
    for i in range(open_at, len(src)):
        if src[i] == "{":
            depth += 1
        elif src[i] == "}":
            depth -= 1
            if depth == 0:
                return i
    raise TransplantError(f"{where}: unbalanced braces after offset {open_at}")


def braced_statement(src: str, marker: str, where: str) -> str:
    """From ``marker`` to the brace closing the first '{' at or after it (inclusive)."""
    start = _unique(src, marker, where)
    end = _matching_brace(src, src.index("{", start), where)
    return src[start : end + 1]


def block_body(src: str, marker: str, where: str) -> str:
    """What lies between the '{' of ``marker``'s block and its closing brace."""
    start = _unique(src, marker, where)
    open_at = src.index("{", start)
    end = _matching_brace(src, open_at, where)
    return src[open_at + 1 : end]


def rest_of_enclosing_block(src: str, marker: str, where: str) -> str:
    """From ``marker`` to just before the '}' that closes the block the marker sits in."""
    start = _unique(src, marker, where)
    depth = 0
    for i in range(start, len(src)):
        if src[i] == "{":
            depth += 1
        elif src[i] == "}":
            if depth == 0:
                return src[start:i]
            depth -= 1
    raise TransplantError(f"{where}: no closing brace after {marker!r}")


def _replace_builtins(code: str) -> str:
    for name, repl in BUILTINS.items():
        code = code.replace(name, repl)
    return code


def closesthit_snippet(src: str, where: str = "closesthit.rchit") -> str:
    direction_valid = braced_statement(src, DIRECTION_VALID_MARKER, where)
    nee = braced_statement(src, NEE_MARKER, where)
    cont = rest_of_enclosing_block(src, CONTINUATION_MARKER, where)
    return (
        f"// Generated from {where} by vulkan_pt/harness/transplant.py: do not edit.\n"
        f"{direction_valid}\n\n"
        f"void transplant_env_nee() {{\n  {_replace_builtins(nee)}\n}}\n\n"
        f"void transplant_continuation() {{\n  {_replace_builtins(cont)}}}\n"
    )


def miss_snippet(src: str, where: str = "miss.rmiss") -> str:
    body = block_body(src, MISS_MAIN_MARKER, where)
    return (
        f"// Generated from {where} by vulkan_pt/harness/transplant.py: do not edit.\n"
        f"void transplant_miss() {{{_replace_builtins(body)}}}\n"
    )


def dims_snippet(src: str, where: str = "include/bindings.glsl") -> str:
    """The random-dimension layout (DIMS_PER_VERTEX, vertex_dim, DIM_*) of bindings.glsl."""
    lines = [m.group(0) for m in _DIM_LINE.finditer(src)]
    names = " ".join(lines)
    for needed in ("DIMS_PER_VERTEX", "vertex_dim", "DIM_ENV_INDEX", "DIM_LOBE"):
        if needed not in names:
            raise TransplantError(f"{where}: no {needed} definition found")
    return (
        f"// Generated from {where} by vulkan_pt/harness/transplant.py: do not edit.\n"
        + "\n".join(lines)
        + "\n"
    )


def write_transplants(shader_dir: Path, out_dir: Path) -> None:
    """Writes transplant/{closesthit,miss,dims}.glsl under ``out_dir`` from ``shader_dir``."""
    shader_dir = Path(shader_dir)
    dest = Path(out_dir) / "transplant"
    dest.mkdir(parents=True, exist_ok=True)
    sources = {
        "closesthit.glsl": (closesthit_snippet, "closesthit.rchit"),
        "miss.glsl": (miss_snippet, "miss.rmiss"),
        "dims.glsl": (dims_snippet, "include/bindings.glsl"),
    }
    for name, (make, rel) in sources.items():
        path = shader_dir / rel
        (dest / name).write_text(make(path.read_text(), str(path)))
