"""Rasterization of UV layouts on a grid of samples: which triangle covers which sample.

Texel space: x = u * res, y = v * res; texel ``(i, j)`` (column ``i``, row ``j``) is the
square ``[i, i+1] x [j, j+1]`` with its center at ``(i + 0.5, j + 0.5)``. A sample grid
is ``(i + ox, j + oy)`` for one offset ``(ox, oy)`` in the texel (centers: 0.5, 0.5).

Triangles are rasterized as row spans (:func:`triangle_spans`): per (triangle, row) the
run of samples inside, found from the row's crossings with the edges, so the work
follows the covered rows, not the samples of the bounding box. Which samples count as
inside is the :class:`FillRule`, an explicit parameter, since its users need different
ones and each must keep deciding exactly as it does:

- :data:`TOP_LEFT`: edge functions with the top-left tie rule, evaluated so that the
  two triangles of a shared edge agree bit for bit: a center on a shared edge counts
  once, a center covered twice is a true overlap (:func:`coverage`, the atlas's overlap
  measure);
- :func:`barycentric_rule`: all barycentrics (float64 planes) >= eps, span ends from
  the exact crossing of the edge lines with the row (the baker's texel samples,
  ``bake.raster``, with eps < 0 so no sample on a shared edge is lost).

Outlines (the packer's charts) are rasterized from their boundary segments:
:func:`segments_fill` (centers inside, even-odd) and :func:`segments_outline` (every
texel a segment touches); :func:`footprint` is both, what a bake writes and a bilinear
filter reads. Everything is vectorized over spans, rows or segments at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def ragged_range(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Item ``i`` repeated ``counts[i]`` times and the position within each repeat.

    counts : (n,) int >= 0. Returns owner, at : (counts.sum(),) int64 with ``owner`` =
    0, 0, .., 1, .. and ``at`` = 0 .. counts[owner] - 1 (the rows of a triangle, the
    columns of a segment, ...).
    """
    owner = np.repeat(np.arange(counts.size), counts)
    return owner, np.arange(owner.size) - np.repeat(np.cumsum(counts) - counts, counts)


def span_counts(row: np.ndarray, start: np.ndarray, stop: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """How many of the spans ``[start, stop)`` of texel ``row`` cover each texel, (rows,
    cols) int64; row, start, stop : (s,) int with 0 <= start, stop <= cols."""
    rows, cols = shape
    diff = np.zeros((rows, cols + 1), dtype=np.int32)
    if row.size:
        np.add.at(diff, (row, start), 1)
        np.add.at(diff, (row, stop), -1)
    return np.cumsum(diff, axis=1)[:, :cols]


@dataclass(frozen=True)
class FillRule:
    """Which samples a triangle covers (see the module text): ``kind`` "top_left" or
    "barycentric" (inside when every barycentric is >= ``eps``: eps < 0 grows the
    triangles, > 0 shrinks them)."""

    kind: str
    eps: float = 0.0

    def __post_init__(self):
        if self.kind not in ("top_left", "barycentric"):
            raise ValueError(f"fill rule must be 'top_left' or 'barycentric', got {self.kind!r}")


#: Edge functions with the top-left tie rule (y up): a sample on an edge belongs to the
#: triangle whose edge there runs downward, or horizontally to the left.
TOP_LEFT = FillRule("top_left")


def barycentric_rule(eps: float) -> FillRule:
    """Samples whose barycentrics are all >= ``eps`` are inside."""
    return FillRule("barycentric", eps)


@dataclass(frozen=True)
class TriangleSpans:
    """Row spans of a sample grid inside triangles, sorted by (row, first column).

    face : (r,) int32 triangle; row : (r,) int64 grid row j; first : (r,) int64 first
    column i; length : (r,) int64 samples (> 0 unless cut by ``one_owner``). For the
    barycentric rule also bary_first : (r, 2) float64, the barycentrics (b1, b2) at the
    span's first sample, and bary_step : (r, 2) float64 their change per column (None
    for the top-left rule).
    """

    face: np.ndarray
    row: np.ndarray
    first: np.ndarray
    length: np.ndarray
    bary_first: np.ndarray | None = None
    bary_step: np.ndarray | None = None


def triangle_spans(tri: np.ndarray, offset: tuple[float, float], shape: tuple[int, int], rule: FillRule,
                   *, one_owner: bool = False) -> TriangleSpans:
    """Row spans of the samples ``(i + ox, j + oy)`` of a (rows, cols) grid inside each
    triangle, ``rule`` deciding the samples on and near edges.

    Parameters
    ----------
    tri : (m, 3, 2) float64
        Triangles in texel units. The barycentric rule takes either orientation and
        skips degenerate triangles; the top-left rule needs counter-clockwise
        triangles of nonzero area (:func:`coverage` orients them).
    offset : (ox, oy)
    shape : (rows, cols)
    rule : FillRule
    one_owner : bool
        Cut a sample claimed by an earlier span of its row from later ones (shared
        edges, overlapping triangles: one owner per sample).
    """
    if rule.kind == "barycentric":
        spans = _barycentric_spans(tri, offset, shape, rule.eps)
    else:
        spans = _top_left_spans(tri, offset, shape)
    face, j, first, last, extra = spans
    order = np.lexsort((first, j))
    face, j, first, last = face[order], j[order], first[order], last[order]
    extra = [a[order] for a in extra]
    if one_owner and face.size:
        # Running maximum of the last column claimed so far in each row (rows ascend,
        # so row * (cols + 1) + last only grows across rows).
        cols = shape[1]
        key = j * (cols + 1) + last
        claimed = np.maximum.accumulate(key)
        prev = np.r_[-1, claimed[:-1]]
        same_row = prev >= j * (cols + 1)
        first = np.where(same_row, np.maximum(first, prev - j * (cols + 1) + 1), first)
    length = np.maximum(last - first + 1, 0)
    if rule.kind != "barycentric":
        return TriangleSpans(face.astype(np.int32), j, first, length)
    A, rest = extra
    x0 = first + offset[0]
    at0 = A[:, 1:] * x0[:, None] + rest[:, 1:]
    return TriangleSpans(face.astype(np.int32), j, first, length, at0, A[:, 1:])


def _barycentric_planes(tri: np.ndarray) -> np.ndarray:
    """Per-face affine maps (x, y) -> (b0, b1, b2): (m, 3, 3) float64 with
    ``b_k = P[:, k, 0] x + P[:, k, 1] y + P[:, k, 2]``; degenerate UV faces get NaN
    (never inside)."""
    a, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    inv = np.divide(1.0, det, out=np.full_like(det, np.nan), where=np.abs(det) > 1e-12)
    P = np.empty((tri.shape[0], 3, 3))
    P[:, 1] = np.column_stack([e2[:, 1], -e2[:, 0], a[:, 1] * e2[:, 0] - a[:, 0] * e2[:, 1]]) * inv[:, None]
    P[:, 2] = np.column_stack([-e1[:, 1], e1[:, 0], a[:, 0] * e1[:, 1] - a[:, 1] * e1[:, 0]]) * inv[:, None]
    P[:, 0] = -P[:, 1] - P[:, 2]
    P[:, 0, 2] += 1.0
    return P


def _barycentric_spans(tri: np.ndarray, offset, shape, eps: float):
    """Spans of the barycentric rule before sorting: face, row j, first and last
    column (r,) and the per-span planes A (r, 3) and rest (r, 3) (each b_k = A_k x +
    rest_k along the row). Each span's ends come from the exact (float64) crossing of
    the three edge lines with the row, so no sample in it needs testing; rows one
    beyond the bounding box are tried (eps < 0 may reach them)."""
    ox, oy = offset
    rows, cols = shape
    P = _barycentric_planes(tri)
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    j0 = np.clip(np.ceil(lo[:, 1] - oy) - 1, 0, rows - 1).astype(np.int64)
    j1 = np.clip(np.floor(hi[:, 1] - oy) + 1, 0, rows - 1).astype(np.int64)
    face, at = ragged_range(np.where(np.isfinite(P).all(axis=(1, 2)), j1 - j0 + 1, 0))
    j = j0[face] + at
    y = j + oy
    A = P[face, :, 0]  # (r, 3): each b_k = A_k x + (B_k y + C_k)
    rest = P[face, :, 1] * y[:, None] + P[face, :, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = (eps - rest) / A  # b_k >= eps  <=>  x >= bound (A > 0) or x <= bound (A < 0)
    left = np.max(np.where(A > 0, bound, -np.inf), axis=1)
    right = np.min(np.where(A < 0, bound, np.inf), axis=1)
    empty = np.any((A == 0) & (rest < eps), axis=1)
    first = np.clip(np.ceil(left - ox), 0, cols).astype(np.int64)
    last = np.clip(np.floor(right - ox), -1, cols - 1).astype(np.int64)
    keep = ~empty & (last >= first)
    return face[keep], j[keep], first[keep], last[keep], (A[keep], rest[keep])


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


def _top_left_spans(P: np.ndarray, offset, shape):
    """Spans of the top-left rule before sorting: face, row j, first and last column
    (r,) of the samples inside counter-clockwise triangles P (t, 3, 2), no extras.

    A sample of the triangle's bounding box is inside when every edge function
    ``sign * (dx (y - ay) - dy (x - ax))`` (:func:`_edge_planes`) is > 0, or 0 on an
    edge that keeps its samples. Along a row each edge function is monotone in x, as
    rounded too, so the samples inside are one run: its ends start at the edges'
    crossings with the row and move until the test itself holds just inside and fails
    just outside (a column or none: the crossings are exact to rounding).
    """
    ox, oy = offset
    rows, cols = shape
    lo = np.clip(np.ceil(P.min(axis=1) - np.array([ox, oy], P.dtype)), 0, [cols, rows]).astype(np.int64)
    hi = np.clip(np.floor(P.max(axis=1) - np.array([ox, oy], P.dtype)) + 1, 0, [cols, rows]).astype(np.int64)
    width = np.maximum(hi[:, 0] - lo[:, 0], 0)
    face, at = ragged_range(np.where(width > 0, np.maximum(hi[:, 1] - lo[:, 1], 0), 0))
    j = lo[face, 1] + at
    y = j + oy
    begin, end = lo[face, 0], hi[face, 0]  # candidate columns [begin, end)
    first, last = begin.copy(), end - 1
    for ax, ay, dx, dy, sign, owns in zip(*(a[face].T for a in _edge_planes(P))):
        along = dx * (y - ay)

        def inside(i, sel, along=along, ax=ax, dy=dy, sign=sign, owns=owns):
            e = sign[sel] * (along[sel] - dy[sel] * (i + ox - ax[sel]))
            return (e > 0) | ((e == 0) & owns[sel])

        with np.errstate(divide="ignore", invalid="ignore"):
            cross = ax + along / dy - ox  # the column where the edge function is 0
        rising, falling = np.flatnonzero(sign * dy < 0), np.flatnonzero(sign * dy > 0)
        low = begin.copy()
        low[rising] = np.clip(np.ceil(cross[rising]), begin[rising], end[rising])
        _settle_first(low, rising, begin, end, inside)
        high = end - 1
        high[falling] = np.clip(np.floor(cross[falling]), begin[falling] - 1, end[falling] - 1)
        _settle_last(high, falling, begin, end, inside)
        flat = np.flatnonzero(dy == 0)  # the same test on the whole row
        high[flat[~inside(begin[flat], flat)]] = -1
        first, last = np.maximum(first, low), np.minimum(last, high)
    keep = last >= first
    return face[keep], j[keep], first[keep], last[keep], ()


def _settle_first(c, sel, begin, end, inside) -> None:
    """For the runs ``sel``, move c (in place) to the first column in [begin, end)
    where ``inside(columns, runs)`` holds (end if none); it holds from some column on."""
    down = sel
    while down.size:
        down = down[(c[down] > begin[down]) & inside(c[down] - 1, down)]
        c[down] -= 1
    up = sel
    while up.size:
        up = up[(c[up] < end[up]) & ~inside(c[up], up)]
        c[up] += 1


def _settle_last(c, sel, begin, end, inside) -> None:
    """For the runs ``sel``, move c (in place) to the last column in [begin, end) where
    ``inside(columns, runs)`` holds (begin - 1 if none); it holds up to some column."""
    up = sel
    while up.size:
        up = up[(c[up] < end[up] - 1) & inside(c[up] + 1, up)]
        c[up] += 1
    down = sel
    while down.size:
        down = down[(c[down] >= begin[down]) & ~inside(c[down], down)]
        c[down] -= 1


def coverage(points: np.ndarray, tris: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """How many triangles cover each texel center (:data:`TOP_LEFT`).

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
    P = points[tris]  # (t, 3, 2)
    area2 = ((P[:, 1, 0] - P[:, 0, 0]) * (P[:, 2, 1] - P[:, 0, 1])
             - (P[:, 1, 1] - P[:, 0, 1]) * (P[:, 2, 0] - P[:, 0, 0]))
    P = np.where((area2 < 0)[:, None, None], P[:, ::-1], P)[area2 != 0]
    spans = triangle_spans(P, (0.5, 0.5), shape, TOP_LEFT)
    return span_counts(spans.row, spans.first, spans.first + spans.length, shape).astype(np.int32)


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
    edge, at = ragged_range(np.maximum(r1 - r0, 0))
    row = r0[edge] + at
    yc = row + 0.5
    t = (yc - p[edge, 1]) / (q[edge, 1] - p[edge, 1])
    xc = p[edge, 0] + t * (q[edge, 0] - p[edge, 0])
    order = np.lexsort((xc, row))
    row, xc = row[order], xc[order]
    # Crossings pair up along each row: inside between the 1st and 2nd, 3rd and 4th...
    start = np.clip(np.ceil(xc[0::2] - 0.5), 0, cols).astype(np.int64)
    stop = np.clip(np.ceil(xc[1::2] - 0.5), 0, cols).astype(np.int64)
    return span_counts(row[0::2], start, stop, shape) > 0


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
    seg, at = ragged_range(np.floor(x1).astype(np.int64) - c0 + 1)
    col = c0[seg] + at
    a = np.maximum(col, x0[seg])
    b = np.minimum(col + 1.0, x1[seg])
    dx = q[seg, 0] - p[seg, 0]
    slope = np.divide(q[seg, 1] - p[seg, 1], dx, out=np.zeros(seg.size), where=dx != 0)
    ya = np.where(dx != 0, p[seg, 1] + slope * (a - p[seg, 0]), p[seg, 1])
    yb = np.where(dx != 0, p[seg, 1] + slope * (b - p[seg, 0]), q[seg, 1])
    r0 = np.floor(np.minimum(ya, yb)).astype(np.int64)
    piece, at = ragged_range(np.floor(np.maximum(ya, yb)).astype(np.int64) - r0 + 1)
    row = r0[piece] + at
    col = col[piece]
    mask = np.zeros((rows, cols), bool)
    ok = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
    mask[row[ok], col[ok]] = True
    return mask


def footprint(p: np.ndarray, q: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Texels a region touches (interior and outline), (rows, cols) bool, from its
    boundary segments ``p -> q`` (see :func:`segments_fill`)."""
    return segments_fill(p, q, shape) | segments_outline(p, q, shape)
