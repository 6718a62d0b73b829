"""Rasterization of UV layouts on a texel grid (vectorized numpy).

Texel ``(i, j)`` (column ``i``, row ``j``) is the square ``[i, i+1] x [j, j+1]`` in texel
coordinates (``uv * resolution``) with its center at ``(i + 0.5, j + 0.5)``.

- :func:`coverage` counts, per texel center, the triangles that cover it, with a
  top-left fill rule evaluated so that the two triangles of a shared edge agree bit for
  bit: a center on a shared edge counts once, a center covered twice is a true overlap.
- :func:`footprint` is conservative: every texel that a region (given by its boundary
  segments) touches at all, its interior or its outline: what a bake writes and a
  bilinear filter reads.
"""

from __future__ import annotations

import numpy as np

#: Triangles per chunk in :func:`coverage` (bounds the temporary arrays).
_CHUNK = 1 << 15


def _edge_planes(P: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per triangle edge ``p -> q`` of counter-clockwise triangles P (t, 3, 2): the
    lexicographically smaller end ``(ax, ay)``, the direction ``(dx, dy)`` from it, the
    sign that restores ``p -> q`` and whether the edge keeps centers lying on it (top-left
    rule, y up: it runs downward, or horizontally to the left); each (t, 3).

    Evaluating ``sign * (dx (y - ay) - dy (x - ax))`` from the smaller end makes the two
    triangles of a shared edge compute exactly negated values, so a center on the edge is
    counted by exactly one of them.
    """
    p, q = P, np.roll(P, -1, axis=1)
    swap = (p[..., 0] > q[..., 0]) | ((p[..., 0] == q[..., 0]) & (p[..., 1] > q[..., 1]))
    a = np.where(swap[..., None], q, p)
    d = np.where(swap[..., None], p, q) - a
    sign = np.where(swap, -1.0, 1.0)
    ddx, ddy = q[..., 0] - p[..., 0], q[..., 1] - p[..., 1]
    owns = (ddy < 0) | ((ddy == 0) & (ddx < 0))
    return a[..., 0], a[..., 1], d[..., 0], d[..., 1], sign, owns


def coverage(points: np.ndarray, tris: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """How many triangles cover each texel center.

    Parameters
    ----------
    points : (k, 2) float
        Vertex positions in texel units.
    tris : (t, 3) int
        Triangles; either orientation (a clockwise, folded triangle still covers texels).
    shape : (rows, cols)

    Returns
    -------
    count : (rows, cols) int32
    """
    rows, cols = shape
    count = np.zeros(rows * cols, dtype=np.int32)
    P = points[tris]  # (t, 3, 2)
    area2 = ((P[:, 1, 0] - P[:, 0, 0]) * (P[:, 2, 1] - P[:, 0, 1])
             - (P[:, 1, 1] - P[:, 0, 1]) * (P[:, 2, 0] - P[:, 0, 0]))
    P = np.where((area2 < 0)[:, None, None], P[:, ::-1], P)[area2 != 0]
    for s in range(0, P.shape[0], _CHUNK):
        _accumulate(P[s:s + _CHUNK], rows, cols, count)
    return count.reshape(rows, cols)


def _accumulate(P: np.ndarray, rows: int, cols: int, count: np.ndarray) -> None:
    lo = np.clip(np.ceil(P.min(axis=1) - 0.5), 0, [cols, rows]).astype(np.int64)
    hi = np.clip(np.floor(P.max(axis=1) - 0.5) + 1, 0, [cols, rows]).astype(np.int64)
    w = np.maximum(hi[:, 0] - lo[:, 0], 0)
    h = np.maximum(hi[:, 1] - lo[:, 1], 0)
    n = w * h
    if n.sum() == 0:
        return
    tri = np.repeat(np.arange(P.shape[0]), n)
    k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    ix = lo[tri, 0] + k % w[tri]
    iy = lo[tri, 1] + k // w[tri]
    x, y = ix + 0.5, iy + 0.5
    ax, ay, dx, dy, sign, owns = _edge_planes(P)
    inside = np.ones(tri.size, bool)
    for k in range(3):
        e = sign[tri, k] * (dx[tri, k] * (y - ay[tri, k]) - dy[tri, k] * (x - ax[tri, k]))
        inside &= (e > 0) | ((e == 0) & owns[tri, k])
    count += np.bincount(iy[inside] * cols + ix[inside], minlength=count.size).astype(np.int32)


def segments_fill(p: np.ndarray, q: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Texels whose center lies inside a region bounded by closed polylines (even-odd
    rule), (rows, cols) bool.

    Parameters
    ----------
    p, q : (e, 2) float
        The region's boundary as segments ``p -> q`` (texel units), in any order and
        direction; together they must form closed loops (outer outlines and holes alike).
    """
    rows, cols = shape
    y0, y1 = np.minimum(p[:, 1], q[:, 1]), np.maximum(p[:, 1], q[:, 1])
    # Rows whose center y + 0.5 lies in [y0, y1): half-open, so a vertex is crossed once.
    r0 = np.clip(np.ceil(y0 - 0.5), 0, rows).astype(np.int64)
    r1 = np.clip(np.ceil(y1 - 0.5), 0, rows).astype(np.int64)
    n = np.maximum(r1 - r0, 0)
    edge = np.repeat(np.arange(p.shape[0]), n)
    row = r0[edge] + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    yc = row + 0.5
    t = (yc - p[edge, 1]) / (q[edge, 1] - p[edge, 1])
    xc = p[edge, 0] + t * (q[edge, 0] - p[edge, 0])
    order = np.lexsort((xc, row))
    row, xc = row[order], xc[order]
    diff = np.zeros((rows, cols + 1), dtype=np.int32)
    if row.size:
        # Crossings pair up along each row: inside between the 1st and 2nd, 3rd and 4th...
        start = np.clip(np.ceil(xc[0::2] - 0.5), 0, cols).astype(np.int64)
        stop = np.clip(np.ceil(xc[1::2] - 0.5), 0, cols).astype(np.int64)
        np.add.at(diff, (row[0::2], start), 1)
        np.add.at(diff, (row[1::2], stop), -1)
    return np.cumsum(diff, axis=1)[:, :cols] > 0


def segments_outline(p: np.ndarray, q: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Every texel the segments ``p -> q`` ((e, 2) float, texel units) touch, (rows,
    cols) bool.

    Each segment is clipped to every texel column strip ``[c, c + 1]`` it crosses; the
    rows between the lowest and the highest point of the clipped piece are the texels it
    touches in that column (a point on a texel border touches both texels).
    """
    rows, cols = shape
    x0, x1 = np.minimum(p[:, 0], q[:, 0]), np.maximum(p[:, 0], q[:, 0])
    c0 = np.floor(x0).astype(np.int64)
    n = np.floor(x1).astype(np.int64) - c0 + 1
    seg = np.repeat(np.arange(p.shape[0]), n)
    col = c0[seg] + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    a = np.maximum(col, x0[seg])
    b = np.minimum(col + 1.0, x1[seg])
    dx = q[seg, 0] - p[seg, 0]
    slope = np.divide(q[seg, 1] - p[seg, 1], dx, out=np.zeros(seg.size), where=dx != 0)
    ya = np.where(dx != 0, p[seg, 1] + slope * (a - p[seg, 0]), p[seg, 1])
    yb = np.where(dx != 0, p[seg, 1] + slope * (b - p[seg, 0]), q[seg, 1])
    r0 = np.floor(np.minimum(ya, yb)).astype(np.int64)
    m = np.floor(np.maximum(ya, yb)).astype(np.int64) - r0 + 1
    piece = np.repeat(np.arange(col.size), m)
    row = r0[piece] + np.arange(m.sum()) - np.repeat(np.cumsum(m) - m, m)
    col = col[piece]
    mask = np.zeros((rows, cols), bool)
    ok = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
    mask[row[ok], col[ok]] = True
    return mask


def footprint(p: np.ndarray, q: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Texels a region touches (interior and outline), (rows, cols) bool, from its
    boundary segments ``p -> q`` (see :func:`segments_fill`)."""
    return segments_fill(p, q, shape) | segments_outline(p, q, shape)
