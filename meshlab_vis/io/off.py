"""OFF (Object File Format, ASCII): ``[ST][C][N][4]OFF``, counts, vertices, polygons.

Vertex colours (``COFF``: RGB or RGBA, bytes 0..255 or floats 0..1) are kept; per-face
colours, texture coordinates (``STOFF``) and normals are read past. Polygons are fan
triangulated.
"""

from __future__ import annotations

import re
from itertools import chain

import numpy as np

from meshlab_vis.errors import MeshError
from meshlab_vis.io.polygons import fan_triangles

_KEYWORD = re.compile(rb"^(ST)?(C)?(N)?(4)?(n)?OFF$", re.IGNORECASE)
_COMMENT = re.compile(rb"#[^\n]*")


def read_off(data: bytes) -> dict:
    """Parse an OFF file's bytes into ``V``, ``F`` and optional ``colors``."""
    if b"\x00" in data[:4096]:
        raise MeshError("binary data in a text OFF file (binary OFF is not supported)")
    lines = _COMMENT.sub(b"", data).split(b"\n")
    lines = [ln.split() for ln in lines]
    lines = [ln for ln in lines if ln]
    if not lines:
        raise MeshError("not an OFF file (it does not start with 'OFF')")
    first = lines[0]
    match = _KEYWORD.match(first[0])
    if match is None:
        raise MeshError("not an OFF file (it does not start with 'OFF')")
    texture, color, normal, four, ndim = (g is not None for g in match.groups())
    if four or ndim:
        raise MeshError("4D / nD OFF files are not supported; a 3D mesh is needed")
    head = first[1:] if len(first) > 1 else (lines[1] if len(lines) > 1 else [])
    body = lines[1:] if len(first) > 1 else lines[2:]
    if len(head) < 2:
        raise MeshError("OFF header needs the vertex and face counts after 'OFF'")
    try:
        nv, nf = int(head[0]), int(head[1])
    except ValueError:
        raise MeshError(f"OFF counts {b' '.join(head[:3]).decode('ascii', 'replace')!r} are not whole numbers") from None
    if nv < 0 or nf < 0:
        raise MeshError(f"OFF declares negative counts ({nv} vertices, {nf} faces)")
    if nv + nf > len(body):
        raise MeshError(f"OFF declares {nv:,} vertices and {nf:,} faces but has only {len(body):,} more lines; "
                        "the file is truncated")
    if nf == 0:
        raise MeshError("the OFF file declares 0 faces: it contains no triangles (a point cloud?)")
    width = 3 + 3 * normal + 2 * texture
    vrows = body[:nv]
    widths = np.fromiter(map(len, vrows), np.int64, nv)
    if nv and widths.min() < 3:
        raise MeshError(f"OFF vertex {int(np.argmin(widths))} has fewer than 3 coordinates")
    out = {}
    try:
        if nv and (widths == widths[0]).all():
            table = np.fromiter(map(float, chain.from_iterable(vrows)), np.float64, int(widths.sum())).reshape(nv, -1)
        else:
            n = int(widths.max()) if nv else 3
            table = np.full((nv, n), np.nan)
            for i, row in enumerate(vrows):  # ragged rows (some with colours): rare
                table[i, :len(row)] = [float(x) for x in row]
    except ValueError:
        raise MeshError("OFF vertex lines hold something that is not a number") from None
    out["V"] = table[:, :3]
    if color and table.shape[1] >= width + 3:
        c = table[:, width:width + 4] if table.shape[1] >= width + 4 else table[:, width:width + 3]
        c = np.where(np.isnan(c), 1.0, c)
        if np.isfinite(c).all():
            out["colors"] = np.clip(c / 255.0 if c.max() > 1.0 else c, 0.0, 1.0)
    out["F"] = _faces(body[nv:nv + nf], nv)
    return out


def _faces(rows: list, nv: int) -> np.ndarray:
    try:
        counts = np.fromiter((int(r[0]) for r in rows), np.int64, len(rows))
    except (ValueError, OverflowError):
        raise MeshError("an OFF face does not start with its corner count") from None
    lengths = np.fromiter(map(len, rows), np.int64, len(rows))
    short = np.nonzero(lengths < counts + 1)[0]
    if short.size:
        raise MeshError(f"OFF face {int(short[0])} declares {int(counts[short[0]])} corners but lists fewer")
    if (counts < 3).any():
        bad = int(np.argmax(counts < 3))
        raise MeshError(f"OFF face {bad} has {int(counts[bad])} corners; a face needs at least 3")
    try:
        if (counts == counts[0]).all():
            k = int(counts[0])
            corners = np.fromiter(map(int, chain.from_iterable(r[1:k + 1] for r in rows)), np.int64, k * len(rows))
        else:
            corners = np.fromiter(map(int, chain.from_iterable(r[1:k + 1] for r, k in zip(rows, counts.tolist()))),
                                  np.int64, int(counts.sum()))
    except (ValueError, OverflowError):
        raise MeshError("an OFF face lists a vertex index that is not a whole number") from None
    if corners.size and (corners.min() < 0 or corners.max() >= nv):
        raise MeshError(f"OFF faces reference vertices outside 0..{nv - 1}; the file is corrupt")
    return corners[fan_triangles(counts)]
