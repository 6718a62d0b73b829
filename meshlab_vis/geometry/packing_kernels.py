"""The packer's compiled loops (numba, cached on disk), over masks kept as runs.

A mask is kept as runs of texels per row, ``(start, lo, hi, w)``: ``start (h + 1,)``,
``lo (s,)``, ``hi (s,)`` int64 and the width ``w``; the set texels of row ``r`` are
``lo[i]..hi[i]`` (inclusive) for ``i`` in ``start[r]..start[r + 1] - 1``, in increasing
order and maximal (runs of a row neither overlap nor touch), in a frame of
``h = start.size - 1`` rows and ``w`` columns (row = v, column = u). Each function is
the run form of a numpy expression, which the tests compare it with: :func:`raster_runs`
of :func:`meshlab_vis.geometry.uv_raster.footprint` and a maximum filter,
:func:`quarter_turn` of ``mask.T[:, ::-1]``, :func:`half_turn` of ``mask[::-1, ::-1]``,
:func:`pair_union` of two rows' ``|``, :func:`row_minus` of ``mask[r] & ~mask[q]``,
:func:`cell_runs` of the blocks' ``any``, :func:`triangles_outline` of ``np.unique``
and :func:`meshlab_vis.geometry.packing.boundary_edges`, :func:`lowest_fit` of a search
over every position. :func:`place` is the packer's step: one chart into the canvas of
:class:`meshlab_vis.geometry.packing.Canvas`. :func:`convex_hull` and
:func:`min_area_angle` align a chart before it is rasterized.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: A quarter turn counter-clockwise, (2, 2): turning a mask's runs by it
#: (:func:`quarter_turn`) maps the texel grid onto itself.
QUARTER_TURN = np.array([[0.0, -1.0], [1.0, 0.0]])
#: Distance of a chart from its mask's frame beyond the padding (texels): keeps a vertex
#: off the texel boundary so rounding cannot push it into the padding.
_MARGIN = 1e-6


@njit(cache=True)
def convex_hull(points):  # pragma: no cover - compiled
    """Convex hull of points, counter-clockwise, without collinear points
    (Andrew's monotone chain).

    Parameters
    ----------
    points : (k, 2) float64

    Returns
    -------
    (h,) int64
        Indices into ``points`` of the hull's corners, counter-clockwise from the
        lexicographically smallest point (x, then y).
    """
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
def min_area_angle(points):  # pragma: no cover - compiled
    """The rotation that aligns the minimum-area bounding rectangle of points
    with the axes (rotating calipers over the hull edges).

    Parameters
    ----------
    points : (k, 2) float64

    Returns
    -------
    angle : float
        Radians (counter-clockwise) that turn the first hull edge of a minimum-area
        rectangle onto the x axis; NaN when the hull has fewer than 3 points.
    wide : bool
        Whether the rectangle is then at least as wide as tall.
    """
    hull = points[convex_hull(points)]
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


@njit(cache=True)
def triangles_outline(t, uv):  # pragma: no cover - compiled
    """The vertices, outline and area of some triangles of a layout: the
    run form of ``np.unique`` and :func:`meshlab_vis.geometry.packing.boundary_edges`.

    Parameters
    ----------
    t : (f, 3) int64
        Triangles (rows of ``uv``); any subset of a chart's, holes allowed.
    uv : (n, 2) float64
        The layout.

    Returns
    -------
    verts : (k,) int64
        The rows of ``uv`` the triangles use, sorted.
    edges : (e, 2) int64
        The outline (edges used by one triangle, in the triangles' direction) as
        positions in ``verts``, in order of the undirected edge key.
    outline : (b,) int64
        The rows of ``uv`` on the outline, sorted.
    area : float
        The triangles' unsigned area (``uv`` units squared).
    """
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
def raster_runs(p, edges, pad, multiple):  # pragma: no cover - compiled
    """The texels a region touches, grown by ``pad`` texels (Chebyshev), as
    runs: the run form of :func:`meshlab_vis.geometry.uv_raster.footprint` followed by
    a maximum filter of size ``2 pad + 1``.

    Parameters
    ----------
    p : (k, 2) float64
        Points in texel units.
    edges : (e, 2) int64
        The region's outline, rows of ``p`` (outer loop and holes, any direction).
    pad : int
    multiple : int
        The frame's sides are rounded up to a multiple of this (empty texels added at
        the high ends).

    Returns
    -------
    start, lo, hi, w
        The runs (see the module text) in a frame of ``h = start.size - 1`` rows.
    sx, sy : float
        Translation from ``p`` to the frame: ``p + (sx, sy)`` lies at least ``pad``
        (and a little more, ``_MARGIN``) inside it.
    """
    sx = pad + _MARGIN - p[:, 0].min()
    sy = pad + _MARGIN - p[:, 1].min()
    w = int(np.ceil(p[:, 0].max() + sx + pad)) + 1
    h = int(np.ceil(p[:, 1].max() + sy + pad)) + 1
    w = -(-w // multiple) * multiple
    h = -(-h // multiple) * multiple
    start, lo, hi = _touched_runs(p[:, 0] + sx, p[:, 1] + sy, edges, h, w, pad)
    # Growing rows: row r is the union of rows r - pad .. r + pad, from unions of pairs
    # of rows 1, 2, 4... apart (row r' of those covers span rows from r' - pad on), the
    # last pair overlapping.
    span, first = 1, -pad
    while 2 * span <= 2 * pad + 1:
        start, lo, hi = pair_union(start, lo, hi, first, span, h + pad)
        span, first = 2 * span, 0
    if span < 2 * pad + 1:
        start, lo, hi = pair_union(start, lo, hi, 0, 2 * pad + 1 - span, h)
    return start, lo, hi, w, sx, sy


@njit(cache=True)
def _touched_runs(px, py, edges, h, w, pad):  # pragma: no cover - compiled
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
        _sort_pairs(t_lo, t_hi, m)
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
def _sort_pairs(key, other, n):  # pragma: no cover - compiled
    """Sort ``key[:n]`` in place, ``other`` along with it (insertion sort: a few items)."""
    for i in range(1, n):
        k, o = key[i], other[i]
        j = i - 1
        while j >= 0 and key[j] > k:
            key[j + 1], other[j + 1] = key[j], other[j]
            j -= 1
        key[j + 1], other[j + 1] = k, o


@njit(cache=True)
def pair_union(start, lo, hi, first, apart, rows):  # pragma: no cover - compiled
    """Runs whose row ``R`` is the union of rows ``R + first`` and
    ``R + first + apart`` of the runs ``(start, lo, hi)`` (rows outside them are empty).

    Parameters
    ----------
    start : (h + 1,) int64
    lo, hi : (s,) int64
    first, apart : int
    rows : int
        Rows of the result.

    Returns
    -------
    start (rows + 1,), lo (s2,), hi (s2,) int64
        The union's runs (same width).
    """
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
def cell_runs(start, lo, hi, w, cell):  # pragma: no cover - compiled
    """The cells of ``cell`` x ``cell`` texels that hold any set texel, as runs:
    the run form of ``mask.reshape(h // cell, cell, w // cell, cell).any(axis=(1, 3))``.

    Parameters
    ----------
    start, lo, hi, w
        Runs of a mask whose sides are multiples of ``cell``.
    cell : int

    Returns
    -------
    start (h / cell + 1,), lo, hi, w / cell
        The cells' runs.
    """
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
def row_minus(start, lo, hi, r, q, out_lo, out_hi, n):  # pragma: no cover - compiled
    """Row ``r`` of runs less the texels of row ``q``: the run form of
    ``mask[r] & ~mask[q]`` (``q`` outside the rows: nothing taken away).

    Parameters
    ----------
    start : (h + 1,) int64
    lo, hi : (s,) int64
    r, q : int
    out_lo, out_hi : (c,) int64
        Written from ``n`` on; room for the runs of both rows together is enough.
    n : int

    Returns
    -------
    int
        The new count of runs in ``out_lo`` / ``out_hi``.
    """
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
def quarter_turn(start, lo, hi, w):  # pragma: no cover - compiled
    """Runs of an (h, w) mask turned by 90 degrees counter-clockwise, the
    run form of ``mask.T[:, ::-1]``: ``(start (w + 1,), lo, hi, h)``, a (w, h) mask.

    Row ``c`` of the turned mask is column ``c`` read upwards, whose runs begin at the
    texels with none above and end at those with none below (found per row as
    differences of runs, so the work follows the runs)."""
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
        nb = row_minus(start, lo, hi, r, r + 1, b_lo, b_hi, nb)
        for i in range(n0, nb):
            b_row[i] = h - 1 - r
            for c in range(b_lo[i], b_hi[i] + 1):
                count[c + 1] += 1
        n0 = ne
        ne = row_minus(start, lo, hi, r, r - 1, e_lo, e_hi, ne)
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
def half_turn(start, lo, hi, w):  # pragma: no cover - compiled
    """Runs of an (h, w) mask turned by 180 degrees, the run form of
    ``mask[::-1, ::-1]``: ``(start (h + 1,), lo, hi, w)``."""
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
def turned(start, lo, hi, w, k):  # pragma: no cover - compiled
    """Runs of an (h, w) mask turned by ``k`` (0..3) quarter turns
    counter-clockwise (a quarter turn where ``k`` is odd, then a half turn where
    ``k >= 2``), the run form of ``np.rot90(mask, k, axes=(1, 0))``: a (w, h) mask's
    runs where ``k`` is odd, else an (h, w) mask's."""
    if k % 2:
        start, lo, hi, w = quarter_turn(start, lo, hi, w)
    if k >= 2:
        start, lo, hi, w = half_turn(start, lo, hi, w)
    return start, lo, hi, w


@njit(cache=True)
def turn_frame(start, lo, hi, w, sx, sy, k):  # pragma: no cover - compiled
    """Runs from :func:`raster_runs` and their shift turned by ``k`` quarter
    turns, exactly (the texel grid maps onto itself).

    In the turned frame ``texel = QUARTER_TURN^k @ p + shift``. The shift turns one
    quarter at a time: ``(h - sy, sx)``, ``h`` the height of the frame before that
    quarter turn.

    Parameters
    ----------
    start, lo, hi, w
        Runs of an (h, w) mask.
    sx, sy : float
        Its shift (as :func:`raster_runs` returns it).
    k : int
        Quarter turns counter-clockwise, 0..3.

    Returns
    -------
    start, lo, hi, w, sx, sy
        The turned runs (:func:`turned`) and shift.
    """
    rows, cols = start.size - 1, w
    for _ in range(k):
        sx, sy = rows - sy, sx
        rows, cols = cols, rows
    t_start, t_lo, t_hi, t_w = turned(start, lo, hi, w, k)
    return t_start, t_lo, t_hi, t_w, sx, sy


@njit(cache=True)
def paint(start, lo, hi, w):  # pragma: no cover - compiled
    """The (h, w) bool mask of the runs ``(start (h + 1,), lo, hi, w)``."""
    h = start.size - 1
    mask = np.zeros((h, w), np.bool_)
    for r in range(h):
        for s in range(start[r], start[r + 1]):
            mask[r, lo[s]:hi[s] + 1] = True
    return mask


@njit(cache=True)
def index_row(occ, nxt_occ, nxt_free, used, longest, r, c0, c1):  # pragma: no cover - compiled
    """Index row ``r`` of an occupancy grid after its columns ``c0..c1-1``
    changed (in place).

    Per column, the first occupied and the first free column at or after it (columns
    right of the change keep theirs; left of it the sweep stops where nothing changes),
    and the row's longest free run. A row indexed for the first time is indexed whole.

    Parameters
    ----------
    occ : (G, n) bool
        The occupancy.
    nxt_occ, nxt_free : (G, n + 1) int32
        The index (column ``n`` holds ``n``); rows not ``used`` are not read.
    used : (G,) bool
        Which rows are indexed (rows never written to are empty).
    longest : (G,) int64
        Each indexed row's longest free run, in cells.
    r, c0, c1 : int
    """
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
def lowest_fit(nxt_occ, nxt_free, used, longest, start, lo, hi, w, rows, best):  # pragma: no cover - compiled
    """Lowest, then leftmost position where a mask of cells meets no occupied
    cell of an indexed grid (:func:`index_row`), if it comes before ``best``.

    Each row is scanned left to right by jumps past the occupied run a mask row meets;
    a position whose rows do not all have a free run as long as the mask's longest run
    in that row is skipped at once. The grid row and the mask row that last stopped the
    scan are tested first: the next positions mostly meet the same obstacle.

    Parameters
    ----------
    nxt_occ, nxt_free : (G, n + 1) int32
    used : (G,) bool
    longest : (G,) int64
        The grid's index (see :func:`index_row`).
    start, lo, hi, w
        Runs of the mask, in cells.
    rows : int
        Positions ``y`` tried: ``0..rows-1``.
    best : int
        Positions at or after this key are not looked at.

    Returns
    -------
    int
        ``y * n + x`` of the position found, else ``best``.
    """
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
def place(points, edges, turns, pad, texels, cells, c_occ, c_free, c_used, c_longest, top):  # pragma: no cover - compiled
    """Pack one chart bottom-left into a canvas (in place), the packer's step.

    Over the chart's turns and their quarter turns, the lowest, then leftmost cell
    position where its cells overlap none (:func:`lowest_fit`); then the chart slides
    down and left texel by texel (up to two cells each) while it meets no occupied
    texel, and is marked in the texels, the cells and the index.

    Parameters
    ----------
    points : (k, 2) float64
        The chart's vertices in texel units.
    edges : (e, 2) int64
        Its outline, rows of ``points``.
    turns : (T, 2, 2) float64
        Rotations to try (each also turned by quarter turns).
    pad : int
        Texels the chart's touched texels are grown by.
    texels : (S, S) bool
        Exact occupancy, ``S = G cell``.
    cells : (G, G) bool
        Occupancy of the cells.
    c_occ, c_free : (G, G + 1) int32
    c_used : (G,) bool
    c_longest : (G,) int64
        The cells' index (:func:`index_row`).
    top : (1,) int64
        Rows of cells at and above ``top[0]`` are empty (raised as charts are placed).

    Returns
    -------
    turn, quarter, x, y, sx, sy
        The turn and the quarter turns used, the frame's offset in texels and the
        shift (``texel = QUARTER_TURN^quarter @ turns[turn] @ p + (sx + x, sy + y)``);
        ``turn`` is -1 where the chart fits nowhere.
    """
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
        start, lo, hi, w, sx, sy = raster_runs(p, edges, pad, cell)
        upright = cell_runs(start, lo, hi, w, cell)
        quarter = quarter_turn(*upright)
        for k in range(4):  # k quarter turns: a quarter turn where odd, a half turn after
            c_start, c_lo, c_hi, wc = quarter if k % 2 else upright
            if k >= 2:
                c_start, c_lo, c_hi, wc = half_turn(c_start, c_lo, c_hi, wc)
            hc = c_start.size - 1
            if hc <= G and wc <= G:
                key = lowest_fit(c_occ, c_free, c_used, c_longest, c_start, c_lo, c_hi, wc,
                              min(G - hc, top[0]) + 1, best)
                if key < best:
                    best, best_t, best_k = key, t, k
                    best_start, best_lo, best_hi, best_w, best_sx, best_sy = start, lo, hi, w, sx, sy
    if best_t < 0:
        return -1, 0, 0, 0, 0.0, 0.0
    start, lo, hi, w, sx, sy = best_start, best_lo, best_hi, best_w, best_sx, best_sy
    start, lo, hi, w, sx, sy = turn_frame(start, lo, hi, w, sx, sy, best_k)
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
        n_lead = row_minus(start, lo, hi, r, r - 1, lead_lo, lead_hi, n_lead)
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
        index_row(cells, c_occ, c_free, c_used, c_longest, R, c0, c1)
    top[0] = max(top[0], r1)
    return best_t, best_k, x, y, sx, sy
