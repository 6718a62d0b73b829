"""Packing charts into the unit square with a gutter given in texels.

Charts are packed at one texel density (texels per model unit, the same for every chart
so a texture has uniform detail) as texel masks: every texel a chart touches (its
interior or its outline), grown by half the gutter (rounded up) in every direction, so
two charts whose grown masks do not overlap keep at least ``gutter`` empty texels between
the texels they touch, and every chart keeps half a gutter from the atlas border.

Charts go largest first, each to the lowest, then leftmost position where its mask
overlaps nothing packed so far (bottom-left fill), in whichever of the tried rotations
lands lowest; it may fill a hole under a chart packed earlier. Positions are searched on
a grid of ``cell`` texels: masks and occupancy are rounded up to whole cells, and each
row of the grid is scanned left to right by jumps over occupied runs (every row of the
grid keeps, per cell, its next occupied and next free cell), so a position costs a few
run tests (a chart is rasterized once per angle; its quarter turns are exact turns of
that raster); the chart then slides down and left texel by texel as far as the exact
occupancy allows. Masks are kept as runs of texels per row from the raster on (built
from the outline's crossings, grown, reduced to cells, turned and placed run by run), so
the work follows a chart's outline and rows rather than its area. The loops are compiled
(numba, cached on disk). A chart that fits nowhere
is split into parts (a callback returns them; each keeps the chart's unfolding, so its
stretch does not change) that are packed in its place, up to ``max_splits`` splits. The
density is the largest found, by steps from a typical utilization and then bisection,
at which every chart fits; the search ends early at the first density that fits with a
utilization of at least ``enough`` (each try packs every chart again).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit

from meshlab_vis.errors import OptionError

#: Utilization the density search starts from, and its first steps (ratios of densities)
#: up after an attempt that fits and down after one that does not; each next step in the
#: same direction is twice as large, until one attempt of each kind brackets the density.
_START_UTILIZATION = 0.77
_STEP_UP = 1.015
_STEP_DOWN = 1.007
#: Lowest density tried, as a fraction of the density at utilization 1.
_SMALLEST = 1e-3
#: Distance of a chart from its mask's frame beyond the padding (texels): keeps a vertex
#: off the texel boundary so rounding cannot push it into the padding.
_MARGIN = 1e-6


@dataclass(frozen=True)
class Piece:
    """One packed piece: a whole chart, or a part of one after splits.

    ``texel = density * uv[c] @ rotation.T + offset`` for the vertices of chart ``c``
    that ``faces`` use.

    Attributes
    ----------
    chart : int
        Index of the chart (in the list given to :func:`pack`).
    faces : (t,) int64
        The chart's triangles (rows of its ``tris``) in this piece.
    rotation : (2, 2) float
        Proper rotation (det +1: the layout keeps its orientation).
    offset : (2,) float
        Translation in texels.
    """

    chart: int
    faces: np.ndarray
    rotation: np.ndarray
    offset: np.ndarray


@dataclass(frozen=True)
class Placement:
    """Every piece and the common density (texels per model unit)."""

    pieces: tuple[Piece, ...]
    density: float


def _rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def min_area_rotation(points: np.ndarray) -> np.ndarray:
    """Rotation that aligns the minimum-area bounding rectangle of ``points`` (k, 2) with
    the axes, wider than tall, (2, 2) float (rotating calipers over the hull edges)."""
    angle, wider = _calipers(np.ascontiguousarray(points, dtype=np.float64))
    if np.isnan(angle):  # collinear or too few points: keep as is
        return np.eye(2)
    R = _rotation(angle)
    if not wider:
        R = _rotation(np.pi / 2) @ R
    return R


def boundary_edges(tris: np.ndarray) -> np.ndarray:
    """Directed edges used by exactly one triangle of ``tris`` (t, 3), (e, 2) int64: the
    outline (outer loop and holes) of the region the triangles cover."""
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    lo, hi = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    key = lo * (int(tris.max()) + 1) + hi
    _, inverse, count = np.unique(key, return_inverse=True, return_counts=True)
    return e[count[inverse] == 1]


def chart_mask(points: np.ndarray, edges: np.ndarray, pad: int, multiple: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The texels a chart touches, grown by ``pad`` texels (Chebyshev), in its own frame:
    :func:`meshlab_vis.geometry.uv_raster.footprint` then a maximum filter of size
    ``2 pad + 1``, compiled, built as runs of texels per row (as the packer uses it).

    Parameters
    ----------
    points : (k, 2) float
        The chart's vertices in texel units.
    edges : (e, 2) int
        Its outline (:func:`boundary_edges`).
    pad : int
    multiple : int
        The mask's sides are rounded up to a multiple of this (empty texels added at
        the high ends).

    Returns
    -------
    mask : (h, w) bool
        Row = texel row (v), column = texel column (u).
    shift : (2,) float
        Translation from ``points`` to the mask's frame.
    """
    start, lo, hi, w, sx, sy = _raster(np.ascontiguousarray(points, dtype=np.float64),
                                       np.ascontiguousarray(edges, dtype=np.int64), int(pad),
                                       int(multiple))
    return _paint(start, lo, hi, w), np.array([sx, sy])


_QUARTER = np.array([[0.0, -1.0], [1.0, 0.0]])
#: Its powers 0..3 (exact: their entries are 0 and +-1).
_QUARTERS = np.array([np.linalg.matrix_power(_QUARTER, k) for k in range(4)])


class _Item:
    """A chart or part of one waiting to be packed: its vertices (rows of the chart's
    layout) and its outline as pairs of positions in ``verts``."""

    __slots__ = ("chart", "faces", "verts", "edges", "area", "base", "points")

    def __init__(self, chart: int, faces: np.ndarray, uv: np.ndarray, tris: np.ndarray):
        self.chart = chart
        self.faces = faces
        self.verts, self.edges, outline, self.area = _outline(tris[faces], uv)
        self.base = min_area_rotation(uv[outline])
        self.points = np.ascontiguousarray(uv[self.verts] @ self.base.T)


class _Canvas:
    """Exact texel occupancy and its grid of cells (``resolution // cell`` per side; the
    texels beyond the last whole cell stay empty), each with, per indexed row, the next
    occupied and the next free column at or after every column (rows never written to
    are not indexed: they are empty), and the rows of cells at and above ``top[0]``
    empty.

    :meth:`place` puts a chart at the lowest, then leftmost cell position over its
    rotations where its cells overlap none (scanning each row by jumps over occupied
    runs), then slides it down and left texel by texel as far as the exact occupancy
    allows, and marks it.
    """

    def __init__(self, resolution: int, cell: int):
        grid = resolution // cell
        size = grid * cell
        self.texels = np.zeros((size, size), bool)
        self.cells = np.zeros((grid, grid), bool)
        self.c_index = (np.empty((grid, grid + 1), np.int32), np.empty((grid, grid + 1), np.int32))
        self.c_used = np.zeros(grid, bool)
        self.c_longest = np.full(grid, grid, np.int64)
        self.top = np.zeros(1, np.int64)

    def place(self, points: np.ndarray, edges: np.ndarray, turns: np.ndarray, pad: int):
        """``(turn, quarter turns, x, y, shift)`` of the placed chart (``points`` (k, 2)
        texel units before ``turns`` (T, 2, 2)), or None where it fits nowhere."""
        t, k, x, y, sx, sy = _place(points, edges, turns, pad, self.texels, self.cells,
                                    *self.c_index, self.c_used, self.c_longest, self.top)
        return None if t < 0 else (t, k, x, y, np.array([sx, sy]))


def _attempt(items: list[_Item], density: float, resolution: int, pad: int, cell: int,
             turns: np.ndarray, split, max_splits: int):
    """Pack every item at one density; the placed pieces, or None if some does not fit.
    An item that fits nowhere is split: ``split(item)`` returns its parts (fewer than two
    when it cannot split)."""
    canvas = _Canvas(resolution, cell)
    queue = sorted(items, key=lambda it: -it.area)
    pieces: list[Piece] = []
    splits = 0
    while queue:
        item = queue.pop(0)
        found = canvas.place(density * item.points, item.edges, turns, pad)
        if found is None:
            parts = split(item) if splits < max_splits else []
            if len(parts) < 2:
                return None
            splits += 1
            queue.extend(parts)
            queue.sort(key=lambda it: -it.area)
            continue
        t, k, x, y, shift = found
        R = _QUARTERS[k] @ turns[t] @ item.base
        pieces.append(Piece(item.chart, item.faces, R, shift + (x, y)))
    return pieces


def pack(charts: list[tuple[np.ndarray, np.ndarray]], *, resolution: int, gutter: int,
         rotations: int = 4, precision: float = 0.005, cell: int = 1,
         split: Callable[[int, np.ndarray], list[np.ndarray]] | None = None,
         max_splits: int = 0, enough: float = 1.0) -> Placement:
    """Pack charts into a ``resolution``^2 texture at the largest common density.

    Parameters
    ----------
    charts : list of (uv (k, 2) float, tris (t, 3) int)
        Each chart's layout at scale 1 (model units) and its triangles.
    resolution, gutter : int
        Texture size and the least number of empty texels between charts.
    rotations : int
        Rotations tried per chart, evenly spaced, after aligning its minimum-area
        bounding rectangle; a multiple of 4.
    precision : float
        Relative precision of the density search.
    cell : int
        Texels per side of a cell of the position grid.
    split : callable, optional
        ``split(chart, faces) -> parts``: splits the triangles ``faces`` of chart
        ``chart`` into connected parts (arrays of the same triangle indices).
    max_splits : int
        Most splits per packing.
    enough : float
        Utilization (chart area over atlas area) at which a packing that fits ends the
        search: no denser one is tried (each try is a whole packing). 1.0 searches on to
        ``precision``.
    """
    if gutter < 0:
        raise OptionError(f"the gutter must be >= 0 texels, got {gutter}")
    pad = (gutter + 1) // 2
    uvs = [np.asarray(uv, dtype=np.float64) for uv, _ in charts]
    tris = [np.asarray(t, dtype=np.int64) for _, t in charts]
    items = [_Item(c, np.arange(t.shape[0]), uvs[c], t) for c, t in enumerate(tris)]
    if rotations < 4 or rotations % 4:
        raise OptionError(f"rotations must be a positive multiple of 4, got {rotations}")
    # Each chart is rasterized at rotations / 4 angles and turned by quarter turns.
    turns = np.array([_rotation(2 * np.pi * k / rotations) for k in range(rotations // 4)])
    total = float(sum(it.area for it in items))
    if not total > 0:
        raise OptionError("the charts have no area to pack")
    full = resolution / np.sqrt(total)

    parts: dict[tuple[int, bytes], list[_Item]] = {}

    def split_item(item: _Item) -> list[_Item]:
        # Parts depend on the faces alone: split each face set once for all attempts.
        key = (item.chart, item.faces.tobytes())
        if key not in parts:
            found = split(item.chart, item.faces) if split is not None and item.faces.size > 1 else []
            parts[key] = [_Item(item.chart, p, uvs[item.chart], tris[item.chart]) for p in found if p.size]
        return parts[key]

    def attempt(d):
        return _attempt(items, d, resolution, pad, cell, turns, split_item, max_splits)

    # Bracket from a typical utilization with steps that double each time, then bisect.
    d = full * np.sqrt(_START_UTILIZATION)
    up, down = _STEP_UP, _STEP_DOWN
    lo = hi = None
    result = None
    while d > full * _SMALLEST:
        pieces = attempt(d)
        if pieces is not None:
            lo, result = d, pieces
            if hi is not None or d >= full * np.sqrt(min(enough, 1.0)) * (1.0 - 1e-9):
                hi = hi or d
                break
            d, up = min(d * up, full), up * up
        else:
            hi = d
            if lo is not None:
                break
            d, down = d / down, down * down
    if result is None:
        raise OptionError(
            f"{len(charts)} charts do not fit in {resolution}x{resolution} texels with a "
            f"{gutter}-texel gutter; raise the resolution or lower the gutter"
        )
    while hi / lo > (1.0 + precision) * (1.0 + 1e-9):
        mid = np.sqrt(lo * hi)
        pieces = attempt(mid)
        if pieces is not None:
            lo, result = mid, pieces
        else:
            hi = mid
    return Placement(tuple(result), float(lo))


# --------------------------------------------------------------------------- compiled loops


@njit(cache=True)
def _hull(points):  # pragma: no cover - compiled
    """Convex hull of (k, 2) points, counter-clockwise, without collinear points: their
    indices (Andrew's monotone chain)."""
    k = points.shape[0]
    # Lexicographic (x, then y): sort by y, then stably by x.
    order = np.argsort(points[:, 1], kind="mergesort")
    order = order[np.argsort(points[order, 0], kind="mergesort")]
    out = np.empty(2 * k + 1, np.int64)
    n = 0
    for sweep in range(2):
        base = n
        for j in range(k):
            i = order[j] if sweep == 0 else order[k - 1 - j]
            while n >= base + 2:
                a, b = out[n - 2], out[n - 1]
                cross = ((points[b, 0] - points[a, 0]) * (points[i, 1] - points[a, 1])
                         - (points[b, 1] - points[a, 1]) * (points[i, 0] - points[a, 0]))
                if cross > 0.0:
                    break
                n -= 1
            out[n] = i
            n += 1
        n -= 1  # the last point of one chain starts the other
    return out[:max(n, 0)]
@njit(cache=True)
def _calipers(points):  # pragma: no cover - compiled
    """Angle that turns the hull edge of the minimum-area bounding rectangle onto the x
    axis (the first such edge; NaN when the hull has fewer than 3 points), and whether
    the rectangle is then at least as wide as tall."""
    hull = points[_hull(points)]
    k = hull.shape[0]
    if k < 3:
        return np.nan, True
    best, best_angle, best_wide = np.inf, 0.0, True
    for i in range(k):
        j = (i + 1) % k
        angle = -np.arctan2(hull[j, 1] - hull[i, 1], hull[j, 0] - hull[i, 0])
        c, s = np.cos(angle), np.sin(angle)
        x0 = y0 = np.inf
        x1 = y1 = -np.inf
        for q in range(k):
            x = hull[q, 0] * c - hull[q, 1] * s
            y = hull[q, 0] * s + hull[q, 1] * c
            x0, x1, y0, y1 = min(x0, x), max(x1, x), min(y0, y), max(y1, y)
        if (x1 - x0) * (y1 - y0) < best:
            best, best_angle, best_wide = (x1 - x0) * (y1 - y0), angle, (y1 - y0) <= (x1 - x0)
    return best_angle, best_wide


# Masks are handled as runs: ``(start (h + 1,), lo (s,), hi (s,), w)``, the set texels of
# row ``r`` being ``lo[i]..hi[i]`` (inclusive) for ``i`` in ``start[r]..start[r + 1] - 1``,
# in increasing order, maximal (runs of a row neither overlap nor touch), in a frame of
# ``h = start.size - 1`` rows and ``w`` columns. Each function is the run form of a numpy
# expression: ``_raster`` of :func:`chart_mask` built from ``uv_raster.footprint`` and a
# maximum filter, ``_turn_runs`` of ``mask.T[:, ::-1]``, ``_half_turn`` of
# ``mask[::-1, ::-1]``, ``_pair_union`` of two rows' ``|``, ``_minus`` of
# ``mask[r] & ~mask[q]``, ``_cells`` of the block ``any``, ``_outline`` of ``np.unique``
# and :func:`boundary_edges`, ``_lowest`` of a search over every position; the tests
# compare them.


@njit(cache=True)
def _outline(t, uv):  # pragma: no cover - compiled
    """The vertices triangles ``t`` (f, 3) of a layout ``uv`` use (sorted), their outline
    (:func:`boundary_edges`, as positions in those vertices, in order of the edge key),
    the outline's vertices (rows of ``uv``, sorted) and the triangles' unsigned area."""
    f = t.shape[0]
    local = np.full(uv.shape[0], -1, np.int64)
    for i in range(f):
        for j in range(3):
            local[t[i, j]] = 0
    verts = np.flatnonzero(local >= 0)
    local[verts] = np.arange(verts.size)
    k = verts.size
    key = np.empty(3 * f, np.int64)
    area = 0.0
    for i in range(f):
        for j in range(3):
            a, b = local[t[i, j]], local[t[i, (j + 1) % 3]]
            key[3 * i + j] = min(a, b) * k + max(a, b)
        p, q, r = t[i, 0], t[i, 1], t[i, 2]
        area += 0.5 * abs((uv[q, 0] - uv[p, 0]) * (uv[r, 1] - uv[p, 1])
                          - (uv[q, 1] - uv[p, 1]) * (uv[r, 0] - uv[p, 0]))
    order = np.argsort(key)
    edges = np.empty((3 * f, 2), np.int64)
    on = np.zeros(k, np.bool_)
    n = 0
    e = 0
    while e < 3 * f:
        run = e + 1
        while run < 3 * f and key[order[run]] == key[order[e]]:
            run += 1
        if run == e + 1:
            i, j = order[e] // 3, order[e] % 3
            a, b = local[t[i, j]], local[t[i, (j + 1) % 3]]
            edges[n, 0], edges[n, 1] = a, b
            on[a] = on[b] = True
            n += 1
        e = run
    return verts, edges[:n], verts[on], area


@njit(cache=True)
def _raster(p, edges, pad, multiple):  # pragma: no cover - compiled
    """Texels the region bounded by ``edges`` of ``p`` (k, 2) touches, grown by ``pad``:
    ``(start, lo, hi, w, shift x, shift y)``, the runs of the mask :func:`chart_mask`
    returns (its sides rounded up to a multiple of ``multiple``)."""
    sx = pad + _MARGIN - p[:, 0].min()
    sy = pad + _MARGIN - p[:, 1].min()
    w = int(np.ceil(p[:, 0].max() + sx + pad)) + 1
    h = int(np.ceil(p[:, 1].max() + sy + pad)) + 1
    w = -(-w // multiple) * multiple
    h = -(-h // multiple) * multiple
    start, lo, hi = _touch(p[:, 0] + sx, p[:, 1] + sy, edges, h, w, pad)
    # Growing rows: row r is the union of rows r - pad .. r + pad, from unions of pairs
    # of rows 1, 2, 4... apart (row r' of those covers span rows from r' - pad on), the
    # last pair overlapping.
    span, first = 1, -pad
    while 2 * span <= 2 * pad + 1:
        start, lo, hi = _pair_union(start, lo, hi, first, span, h + pad)
        span, first = 2 * span, 0
    if span < 2 * pad + 1:
        start, lo, hi = _pair_union(start, lo, hi, 0, 2 * pad + 1 - span, h)
    return start, lo, hi, w, sx, sy


@njit(cache=True)
def _touch(px, py, edges, h, w, pad):  # pragma: no cover - compiled
    """Runs of the texels (``h`` x ``w``) the region bounded by ``edges`` of the points
    ``(px, py)`` touches: those its outline crosses (per texel column, the rows between
    the low and the high end of the piece of an edge in it) and those whose center is
    inside (even-odd: per row, between the 1st and 2nd crossing of the row's center line,
    the 3rd and 4th...), as ``(start, lo, hi)``, each run widened by ``pad`` (clipped to
    the frame)."""
    ne = edges.shape[0]
    # Room: an edge touches at most (its columns + its rows + 2) texels, each one item.
    cap_o = 0
    cap_x = 0
    for e in range(ne):
        a, b = edges[e, 0], edges[e, 1]
        cap_o += (int(np.floor(max(px[a], px[b]))) - int(np.floor(min(px[a], px[b])))
                  + abs(int(np.floor(py[b])) - int(np.floor(py[a]))) + 3)
        cap_x += abs(int(np.ceil(py[b] - 0.5)) - int(np.ceil(py[a] - 0.5)))
    o_row = np.empty(cap_o, np.int64)
    o_lo = np.empty(cap_o, np.int64)
    o_hi = np.empty(cap_o, np.int64)
    o_count = np.zeros(h + 1, np.int64)
    x_row = np.empty(cap_x, np.int64)
    x_col = np.empty(cap_x, np.int64)
    x_count = np.zeros(h + 1, np.int64)
    n_o = 0
    n_x = 0
    for e in range(ne):
        ax, ay = px[edges[e, 0]], py[edges[e, 0]]
        bx, by = px[edges[e, 1]], py[edges[e, 1]]
        # Outline: per texel column the piece of the edge in it covers rows lo..hi. The
        # piece of one column starts where the previous one ends (at the same y, the
        # same expression): the row they share extends the previous column's item.
        x0, x1 = min(ax, bx), max(ax, bx)
        dx = bx - ax
        slope = (by - ay) / dx if dx != 0.0 else 0.0
        ya = ay + slope * (x0 - ax) if dx != 0.0 else ay
        shared, shared_item = int(np.floor(ya)), -1
        for col in range(int(np.floor(x0)), int(np.floor(x1)) + 1):
            yb = ay + slope * (min(col + 1.0, x1) - ax) if dx != 0.0 else by
            end = int(np.floor(yb))
            end_item = -1
            if 0 <= col < w:
                for row in range(max(min(shared, end), 0), min(max(shared, end), h - 1) + 1):
                    if row == shared and shared_item >= 0:
                        item = shared_item
                        o_hi[item] = col
                    else:
                        item = n_o
                        o_row[item], o_lo[item], o_hi[item] = row, col, col
                        o_count[row + 1] += 1
                        n_o += 1
                    if row == end:
                        end_item = item
            shared, shared_item = end, end_item
        # Fill: the edge crosses the centers' rows in [y0, y1) (half-open: a vertex once).
        y0, y1 = min(ay, by), max(ay, by)
        r0 = min(max(int(np.ceil(y0 - 0.5)), 0), h)
        r1 = min(max(int(np.ceil(y1 - 0.5)), 0), h)
        for row in range(r0, r1):
            t = (row + 0.5 - ay) / (by - ay)
            xc = ax + t * (bx - ax)
            x_row[n_x] = row
            x_col[n_x] = min(max(int(np.ceil(xc - 0.5)), 0), w)
            x_count[row + 1] += 1
            n_x += 1
    # Bucket both by row.
    o_start = np.cumsum(o_count)
    x_start = np.cumsum(x_count)
    o_at = o_start[:-1].copy()
    x_at = x_start[:-1].copy()
    b_lo = np.empty(n_o, np.int64)
    b_hi = np.empty(n_o, np.int64)
    for i in range(n_o):
        j = o_at[o_row[i]]
        b_lo[j], b_hi[j] = o_lo[i], o_hi[i]
        o_at[o_row[i]] += 1
    cross = np.empty(n_x, np.int64)
    for i in range(n_x):
        cross[x_at[x_row[i]]] = x_col[i]
        x_at[x_row[i]] += 1
    # Per row: the fill's intervals and the outline's items, sorted and merged.
    most = 1
    for r in range(h):
        most = max(most, x_count[r + 1] // 2 + 1 + o_count[r + 1])
    t_lo = np.empty(most, np.int64)
    t_hi = np.empty(most, np.int64)
    start = np.zeros(h + 1, np.int64)
    lo = np.empty(n_x // 2 + h + n_o, np.int64)
    hi = np.empty(n_x // 2 + h + n_o, np.int64)
    s = 0
    for r in range(h):
        c0, c1 = x_start[r], x_start[r + 1]
        for i in range(c0 + 1, c1):  # insertion sort: a few crossings
            c, j = cross[i], i - 1
            while j >= c0 and cross[j] > c:
                cross[j + 1] = cross[j]
                j -= 1
            cross[j + 1] = c
        m = 0
        for i in range(c0, c1, 2):
            stop = cross[i + 1] if i + 1 < c1 else w  # an unpaired crossing fills to the end
            if stop > cross[i]:
                t_lo[m], t_hi[m] = cross[i], stop - 1
                m += 1
        for i in range(o_start[r], o_start[r + 1]):
            t_lo[m], t_hi[m] = b_lo[i], b_hi[i]
            m += 1
        _sort(t_lo, t_hi, m)
        for i in range(m):
            s = _append_run(lo, hi, start[r], s, max(t_lo[i] - pad, 0), min(t_hi[i] + pad, w - 1))
        start[r + 1] = s
    return start, lo[:s], hi[:s]


@njit(cache=True)
def _append_run(lo, hi, row, n, u, v):  # pragma: no cover - compiled
    """Append the run ``u..v`` (runs arrive in order of ``u``) to a row whose runs start
    at ``row`` and end before ``n``, merged into the row's last run where they touch or
    overlap; returns the new count."""
    if n > row and u <= hi[n - 1] + 1:
        hi[n - 1] = max(hi[n - 1], v)
        return n
    lo[n], hi[n] = u, v
    return n + 1


@njit(cache=True)
def _sort(key, other, n):  # pragma: no cover - compiled
    """Sort ``key[:n]`` in place, ``other`` along with it (insertion sort: a few items)."""
    for i in range(1, n):
        k, o = key[i], other[i]
        j = i - 1
        while j >= 0 and key[j] > k:
            key[j + 1], other[j + 1] = key[j], other[j]
            j -= 1
        key[j + 1], other[j + 1] = k, o


@njit(cache=True)
def _pair_union(start, lo, hi, first, apart, rows):  # pragma: no cover - compiled
    """Runs of a mask of ``rows`` rows whose row ``R`` is the union of rows ``R + first``
    and ``R + first + apart`` of the runs ``(start, lo, hi)`` (those that exist)."""
    h = start.size - 1
    out_start = np.zeros(rows + 1, np.int64)
    out_lo = np.empty(2 * lo.size, np.int64)  # each row is in two unions at most
    out_hi = np.empty(2 * lo.size, np.int64)
    m = 0
    for R in range(rows):
        a, b = R + first, R + first + apart
        i = i1 = j = j1 = 0
        if 0 <= a < h:
            i, i1 = start[a], start[a + 1]
        if 0 <= b < h:
            j, j1 = start[b], start[b + 1]
        row = m
        while i < i1 or j < j1:  # merge in order of lo
            if j >= j1 or (i < i1 and lo[i] <= lo[j]):
                u, v = lo[i], hi[i]
                i += 1
            else:
                u, v = lo[j], hi[j]
                j += 1
            m = _append_run(out_lo, out_hi, row, m, u, v)
        out_start[R + 1] = m
    return out_start, out_lo[:m], out_hi[:m]


@njit(cache=True)
def _cells(start, lo, hi, w, cell):  # pragma: no cover - compiled
    """Runs of the cells of ``cell`` x ``cell`` texels that hold any texel of the mask of
    runs ``(start, lo, hi, w)`` (its sides a multiple of ``cell``), and their width: per
    row of cells the union of its texel rows' runs, divided by ``cell``."""
    h = start.size - 1
    rows = h // cell
    out_start = np.zeros(rows + 1, np.int64)
    out_lo = np.empty(lo.size, np.int64)
    out_hi = np.empty(lo.size, np.int64)
    at = np.empty(cell, np.int64)
    m = 0
    for R in range(rows):
        r0 = R * cell
        for r in range(cell):
            at[r] = start[r0 + r]
        row = m
        while True:  # merge the texel rows' runs in order of lo
            pick = -1
            for r in range(cell):
                i = at[r]
                if i < start[r0 + r + 1] and (pick < 0 or lo[i] < lo[at[pick]]):
                    pick = r
            if pick < 0:
                break
            i = at[pick]
            at[pick] = i + 1
            m = _append_run(out_lo, out_hi, row, m, lo[i] // cell, hi[i] // cell)
        out_start[R + 1] = m
    return out_start, out_lo[:m], out_hi[:m], w // cell


@njit(cache=True)
def _minus(start, lo, hi, r, q, out_lo, out_hi, n):  # pragma: no cover - compiled
    """Write the runs of row ``r`` less the texels of row ``q`` (none where ``q`` is no
    row) to ``out_lo/out_hi`` from ``n`` on; returns the new count (at most the two
    rows' runs together more)."""
    j, j1 = 0, 0
    if 0 <= q < start.size - 1:
        j, j1 = start[q], start[q + 1]
    for s in range(start[r], start[r + 1]):
        cur, end = lo[s], hi[s]
        while j < j1 and hi[j] < cur:
            j += 1
        while cur <= end:
            if j >= j1 or lo[j] > end:
                out_lo[n], out_hi[n] = cur, end
                n += 1
                break
            if lo[j] > cur:
                out_lo[n], out_hi[n] = cur, lo[j] - 1
                n += 1
            cur = max(cur, hi[j] + 1)
            if hi[j] <= end:
                j += 1
    return n


@njit(cache=True)
def _turn_runs(start, lo, hi, w):  # pragma: no cover - compiled
    """Runs of ``mask.T[:, ::-1]`` (the mask turned by 90 degrees counter-clockwise) and
    their width (the mask's height): row ``c`` of the turned mask is column ``c`` read
    upwards, whose runs begin at the texels with none above and end at those with none
    below (found per row as differences of runs, so the work follows the runs)."""
    h = start.size - 1
    cap = 2 * lo.size + 1
    b_row = np.empty(cap, np.int64)
    b_lo = np.empty(cap, np.int64)
    b_hi = np.empty(cap, np.int64)
    e_row = np.empty(cap, np.int64)
    e_lo = np.empty(cap, np.int64)
    e_hi = np.empty(cap, np.int64)
    count = np.zeros(w + 1, np.int64)
    nb = ne = 0
    for r in range(h - 1, -1, -1):  # turned column j = h - 1 - r, increasing
        n0 = nb
        nb = _minus(start, lo, hi, r, r + 1, b_lo, b_hi, nb)
        for i in range(n0, nb):
            b_row[i] = h - 1 - r
            for c in range(b_lo[i], b_hi[i] + 1):
                count[c + 1] += 1
        n0 = ne
        ne = _minus(start, lo, hi, r, r - 1, e_lo, e_hi, ne)
        for i in range(n0, ne):
            e_row[i] = h - 1 - r
    out_start = np.cumsum(count)
    out_lo = np.empty(out_start[w], np.int64)
    out_hi = np.empty(out_start[w], np.int64)
    at = out_start[:-1].copy()
    for i in range(nb):
        for c in range(b_lo[i], b_hi[i] + 1):
            out_lo[at[c]] = b_row[i]
            at[c] += 1
    at[:] = out_start[:-1]
    for i in range(ne):
        for c in range(e_lo[i], e_hi[i] + 1):
            out_hi[at[c]] = e_row[i]
            at[c] += 1
    return out_start, out_lo, out_hi, h


@njit(cache=True)
def _half_turn(start, lo, hi, w):  # pragma: no cover - compiled
    """Runs of ``mask[::-1, ::-1]`` (the mask turned by 180 degrees) and their width."""
    h = start.size - 1
    n = lo.size
    out_start = np.empty(h + 1, np.int64)
    out_lo = np.empty(n, np.int64)
    out_hi = np.empty(n, np.int64)
    for r in range(h + 1):
        out_start[r] = n - start[h - r]
    for i in range(n):
        out_lo[n - 1 - i] = w - 1 - hi[i]
        out_hi[n - 1 - i] = w - 1 - lo[i]
    return out_start, out_lo, out_hi, w


@njit(cache=True)
def _turned(start, lo, hi, w, k):  # pragma: no cover - compiled
    """Runs turned by ``k`` (0..3) quarter turns counter-clockwise: a quarter turn where
    ``k`` is odd, then a half turn where ``k >= 2``."""
    if k % 2:
        start, lo, hi, w = _turn_runs(start, lo, hi, w)
    if k >= 2:
        start, lo, hi, w = _half_turn(start, lo, hi, w)
    return start, lo, hi, w


@njit(cache=True)
def _turn_frame(start, lo, hi, w, sx, sy, k):  # pragma: no cover - compiled
    """Runs from :func:`_raster` and their shift turned by ``k`` quarter turns, exactly
    (the texel grid maps onto itself): ``texel = _QUARTER^k @ p + shift`` in the turned
    frame. The shift turns one quarter at a time: ``(h - sy, sx)``, ``h`` the height
    of the frame before that quarter turn."""
    rows, cols = start.size - 1, w
    for _ in range(k):
        sx, sy = rows - sy, sx
        rows, cols = cols, rows
    t_start, t_lo, t_hi, t_w = _turned(start, lo, hi, w, k)
    return t_start, t_lo, t_hi, t_w, sx, sy


@njit(cache=True)
def _paint(start, lo, hi, w):  # pragma: no cover - compiled
    """The (h, w) bool mask of runs."""
    h = start.size - 1
    mask = np.zeros((h, w), np.bool_)
    for r in range(h):
        for s in range(start[r], start[r + 1]):
            mask[r, lo[s]:hi[s] + 1] = True
    return mask


@njit(cache=True)
def _index_row(occ, nxt_occ, nxt_free, used, longest, r, c0, c1):  # pragma: no cover - compiled
    """Index row ``r`` of ``occ`` after columns ``c0..c1-1`` changed: per column the
    first set and the first clear column at or after it (columns right of the change
    keep theirs; left of it the sweep stops where nothing changes), and the row's
    longest free run."""
    n = occ.shape[1]
    if not used[r]:  # a fresh row: index every column
        used[r] = True
        c0, c1 = 0, n
        nxt_occ[r, n] = n
        nxt_free[r, n] = n
    o, f = nxt_occ[r, c1], nxt_free[r, c1]  # those of column c + 1, kept as the sweep goes
    for c in range(c1 - 1, -1, -1):
        if occ[r, c]:
            o = c
        else:
            f = c
        if c < c0 and nxt_occ[r, c] == o and nxt_free[r, c] == f:
            break
        nxt_occ[r, c] = o
        nxt_free[r, c] = f
    run = 0
    c = nxt_free[r, 0]
    while c < n:
        run = max(run, nxt_occ[r, c] - c)
        c = nxt_free[r, nxt_occ[r, c]]
    longest[r] = run


@njit(cache=True)
def _clear_at(nxt_occ, nxt_free, used, start, lo, hi, x, y, first):  # pragma: no cover - compiled
    """``(x, -1)`` where the runs (of a mask of cells) at offset (x, y) meet nothing
    occupied; else, for the first run that does (mask rows tested from ``first`` on,
    then from 0), the least ``x`` that clears it and its mask row: every position in
    between still meets the occupied run it meets."""
    h = start.size - 1
    for i in range(h):
        r = first + i if first + i < h else first + i - h
        if not used[y + r]:
            continue
        for s in range(start[r], start[r + 1]):
            o = nxt_occ[y + r, x + lo[s]]
            if o <= x + hi[s]:
                return nxt_free[y + r, o] - lo[s], r
    return x, -1


@njit(cache=True)
def _lowest(nxt_occ, nxt_free, used, longest, start, lo, hi, w, rows, best):  # pragma: no cover - compiled
    """Lowest, then leftmost position ``y * n + x`` (rows ``0..rows-1``) where the runs
    fit, if below ``best``; else ``best``. Each row is scanned left to right by jumps
    past the occupied run a mask row meets; a position whose rows do not all have a
    free run as long as the mask's longest run in that row is skipped at once. The grid
    row (``blocked``) and the mask row (``meets``) that last stopped the scan are tested
    first: the next positions mostly meet the same obstacle."""
    n = nxt_occ.shape[1] - 1
    h = start.size - 1
    wide = np.zeros(h, np.int64)
    for r in range(h):
        for s in range(start[r], start[r + 1]):
            wide[r] = max(wide[r], hi[s] - lo[s] + 1)
    blocked = -1
    meets = 0
    for y in range(rows):
        if y * n >= best:
            break
        if y <= blocked and used[blocked] and longest[blocked] < wide[blocked - y]:
            continue
        short = False
        for r in range(h):
            if used[y + r] and longest[y + r] < wide[r]:
                short, blocked = True, y + r
                break
        if short:
            continue
        x = 0
        while x <= n - w and y * n + x < best:
            x, r = _clear_at(nxt_occ, nxt_free, used, start, lo, hi, x, y, meets)
            if r < 0:
                return y * n + x
            meets = r
    return best


@njit(cache=True)
def _place(points, edges, turns, pad, texels, cells, c_occ, c_free, c_used, c_longest, top):  # pragma: no cover - compiled
    """Pack one chart bottom-left (see :class:`_Canvas`); ``(turn, quarter turns, x, y,
    shift x, shift y)`` or turn -1 where it fits nowhere."""
    G = cells.shape[0]
    cell = texels.shape[0] // G
    best, best_t, best_k = G * G, -1, 0
    empty = np.zeros(1, np.int64)
    best_start, best_lo, best_hi, best_w = empty, empty[:0], empty[:0], 0
    best_sx = best_sy = 0.0
    p = np.empty_like(points)
    for t in range(turns.shape[0]):
        for i in range(points.shape[0]):
            p[i, 0] = turns[t, 0, 0] * points[i, 0] + turns[t, 0, 1] * points[i, 1]
            p[i, 1] = turns[t, 1, 0] * points[i, 0] + turns[t, 1, 1] * points[i, 1]
        start, lo, hi, w, sx, sy = _raster(p, edges, pad, cell)
        upright = _cells(start, lo, hi, w, cell)
        quarter = _turn_runs(*upright)
        for k in range(4):  # k quarter turns: a quarter turn where odd, a half turn after
            c_start, c_lo, c_hi, wc = quarter if k % 2 else upright
            if k >= 2:
                c_start, c_lo, c_hi, wc = _half_turn(c_start, c_lo, c_hi, wc)
            hc = c_start.size - 1
            if hc <= G and wc <= G:
                key = _lowest(c_occ, c_free, c_used, c_longest, c_start, c_lo, c_hi, wc,
                              min(G - hc, top[0]) + 1, best)
                if key < best:
                    best, best_t, best_k = key, t, k
                    best_start, best_lo, best_hi, best_w, best_sx, best_sy = start, lo, hi, w, sx, sy
    if best_t < 0:
        return -1, 0, 0, 0, 0.0, 0.0
    start, lo, hi, w, sx, sy = best_start, best_lo, best_hi, best_w, best_sx, best_sy
    start, lo, hi, w, sx, sy = _turn_frame(start, lo, hi, w, sx, sy, best_k)
    h = start.size - 1
    x, y = (best % G) * cell, (best // G) * cell
    # The cells overlap none: nor do the texels. Slide down, then left, texel by texel
    # (up to two cells) while nothing is hit: a step from a clear position can only hit
    # what the leading texels (those with none below in each column, and the low end of
    # each row's runs) enter.
    lead_row = np.empty(2 * lo.size + 1, np.int64)
    lead_lo = np.empty(2 * lo.size + 1, np.int64)
    lead_hi = np.empty(2 * lo.size + 1, np.int64)
    n_lead = 0
    for r in range(h):
        n0 = n_lead
        n_lead = _minus(start, lo, hi, r, r - 1, lead_lo, lead_hi, n_lead)
        lead_row[n0:n_lead] = r
    for step in range(2 * cell):
        hit = y == 0
        for i in range(n_lead):
            if hit:
                break
            for c in range(x + lead_lo[i], x + lead_hi[i] + 1):
                if texels[y + lead_row[i] - 1, c]:
                    hit = True
                    break
        if hit:
            break
        y -= 1
    for step in range(2 * cell):
        hit = x == 0
        for r in range(h):
            for s in range(start[r], start[r + 1]):
                hit = hit or texels[y + r, x + lo[s] - 1]
            if hit:
                break
        if hit:
            break
        x -= 1
    for r in range(h):
        for s in range(start[r], start[r + 1]):
            texels[y + r, x + lo[s]:x + hi[s] + 1] = True
            cells[(y + r) // cell, (x + lo[s]) // cell:(x + hi[s]) // cell + 1] = True
    r0, r1, c0, c1 = y // cell, -(-(y + h) // cell), x // cell, -(-(x + w) // cell)
    for R in range(r0, r1):
        _index_row(cells, c_occ, c_free, c_used, c_longest, R, c0, c1)
    top[0] = max(top[0], r1)
    return best_t, best_k, x, y, sx, sy
