"""A minimal binary little-endian PLY writer: vertex x y z [nx ny nz] [u v], face vertex_indices."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def write_ply(
    path: Path,
    positions: np.ndarray,
    indices: np.ndarray,
    normals: np.ndarray | None = None,
    texcoords: np.ndarray | None = None,
) -> None:
    """Write a triangle mesh; uv is written as given (Mitsuba's PLY loader does not flip v)."""
    n = len(positions)
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    columns = [np.asarray(positions, dtype=np.float32)]
    if normals is not None:
        fields += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
        columns.append(np.asarray(normals, dtype=np.float32))
    if texcoords is not None:
        fields += [("u", "<f4"), ("v", "<f4")]
        columns.append(np.asarray(texcoords, dtype=np.float32))
    vertices = np.empty(n, dtype=fields)
    flat = np.concatenate(columns, axis=1)
    for k, (name, _) in enumerate(fields):
        vertices[name] = flat[:, k]

    tri = np.asarray(indices, dtype=np.uint32).reshape(-1, 3)
    faces = np.empty(len(tri), dtype=[("count", "u1"), ("idx", "<u4", (3,))])
    faces["count"] = 3
    faces["idx"] = tri

    header = ["ply", "format binary_little_endian 1.0", f"element vertex {n}"]
    header += [f"property float {name}" for name, _ in fields]
    header += [f"element face {len(tri)}", "property list uchar uint vertex_indices", "end_header"]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(vertices.tobytes())
        f.write(faces.tobytes())
