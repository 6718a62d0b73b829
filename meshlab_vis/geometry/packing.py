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
(:mod:`meshlab_vis.geometry.packing_kernels`); this module is their Python layer. A chart
that fits nowhere is split into parts (a callback returns them; each keeps the chart's
unfolding, so its stretch does not change) that are packed in its place, up to
``max_splits`` splits. The density is the largest found, by steps from the utilization
``ATLAS.pack_enough`` and then bisection, at which every chart fits; the search ends
early at the first density that fits with a utilization of at least ``enough`` (each
try packs every chart again). Bottom-left fill is not monotone in the density (a denser
try may fit where a sparser one did not), so where the search ends below the
utilization ``ATLAS_DENSITY.target`` more tries follow, at utilizations from a little
above the target down to it, on the search's grid and on one of half its cell, and then
below the target in steps down to what the search found: each try packs again with the
chart that fitted nowhere moved ahead of the others, up to ``ATLAS_DENSITY.restarts``
times (a chart that is hard to place gets its room before the smaller ones have
fragmented the square); the first that fits wins.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from meshlab_vis.defaults import ATLAS, ATLAS_DENSITY
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry import packing_kernels as kernels

#: First steps of the density search (ratios of densities) up after an attempt that fits
#: and down after one that does not, from the density of utilization
#: ``ATLAS.pack_enough``; each next step in the same direction is twice as large, until
#: one attempt of each kind brackets the density.
_STEP_UP = 1.015
_STEP_DOWN = 1.007
#: Lowest density tried, as a fraction of the density at utilization 1.
_SMALLEST = 1e-3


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
    angle, wider = kernels.min_area_angle(np.ascontiguousarray(points, dtype=np.float64))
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
    start, lo, hi, w, sx, sy = kernels.raster_runs(np.ascontiguousarray(points, dtype=np.float64),
                                                   np.ascontiguousarray(edges, dtype=np.int64),
                                                   int(pad), int(multiple))
    return kernels.paint(start, lo, hi, w), np.array([sx, sy])


#: Powers 0..3 of the quarter turn (exact: their entries are 0 and +-1).
_QUARTERS = np.array([np.linalg.matrix_power(kernels.QUARTER_TURN, k) for k in range(4)])


class _Item:
    """A chart or part of one waiting to be packed: its vertices (rows of the chart's
    layout) and its outline as pairs of positions in ``verts``."""

    __slots__ = ("chart", "faces", "verts", "edges", "area", "base", "points")

    def __init__(self, chart: int, faces: np.ndarray, uv: np.ndarray, tris: np.ndarray):
        self.chart = chart
        self.faces = faces
        self.verts, self.edges, outline, self.area = kernels.triangles_outline(tris[faces], uv)
        self.base = min_area_rotation(uv[outline])
        self.points = np.ascontiguousarray(uv[self.verts] @ self.base.T)


class Canvas:
    """The packer's occupancy: exact texels and a grid of cells, with the index its
    search reads.

    :meth:`place` puts a chart at the lowest, then leftmost cell position over its
    rotations where its cells overlap none (scanning each row by jumps over occupied
    runs), then slides it down and left texel by texel as far as the exact occupancy
    allows, and marks it (:func:`meshlab_vis.geometry.packing_kernels.place`).

    Attributes
    ----------
    texels : (S, S) bool
        Exact occupancy, ``S = G cell`` (the texels beyond the last whole cell of the
        texture stay out).
    cells : (G, G) bool
        Which cells hold an occupied texel, ``G = resolution // cell``.
    c_index : ((G, G + 1) int32, (G, G + 1) int32)
        Per indexed row of cells, the next occupied and the next free cell at or after
        every column (:func:`meshlab_vis.geometry.packing_kernels.index_row`).
    c_used : (G,) bool
        Which rows of cells are indexed (rows never written to are empty).
    c_longest : (G,) int64
        Each indexed row's longest free run of cells.
    top : (1,) int64
        Rows of cells at and above ``top[0]`` are empty.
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
        t, k, x, y, sx, sy = kernels.place(points, edges, turns, pad, self.texels, self.cells,
                                           *self.c_index, self.c_used, self.c_longest, self.top)
        return None if t < 0 else (t, k, x, y, np.array([sx, sy]))


def _attempt(items: list[_Item], density: float, resolution: int, pad: int, cell: int,
             turns: np.ndarray, split, max_splits: int, restarts: int = 0):
    """Pack every item at one density; the placed pieces, or None if some does not fit.
    An item that fits nowhere is split: ``split(item)`` returns its parts (fewer than two
    when it cannot split). Where one still fits nowhere, the packing starts again up to
    ``restarts`` times with that item's chart moved ahead of the others (largest first
    among the charts moved so far, then the rest largest first): a chart that is hard
    to place gets the room before the rest has fragmented it."""
    first: list[int] = []
    for _ in range(restarts + 1):
        canvas = Canvas(resolution, cell)
        ahead = {c: k for k, c in enumerate(first)}
        queue = sorted(items, key=lambda it: (ahead.get(it.chart, len(first)), -it.area))
        pieces: list[Piece] = []
        splits = 0
        failed = None
        while queue:
            item = queue.pop(0)
            found = canvas.place(density * item.points, item.edges, turns, pad)
            if found is None:
                parts = split(item) if splits < max_splits else []
                if len(parts) < 2:
                    failed = item.chart
                    break
                splits += 1
                queue.extend(parts)
                queue.sort(key=lambda it: (ahead.get(it.chart, len(first)), -it.area))
                continue
            t, k, x, y, shift = found
            R = _QUARTERS[k] @ turns[t] @ item.base
            pieces.append(Piece(item.chart, item.faces, R, shift + (x, y)))
        if failed is None:
            return pieces
        if failed in ahead:
            break  # moving it ahead already did not help
        first.append(failed)
    return None


def pack(charts: list[tuple[np.ndarray, np.ndarray]], *, resolution: int, gutter: int,
         rotations: int = 4, precision: float = 0.005, cell: int = 1,
         split: Callable[[int, np.ndarray], list[np.ndarray]] | None = None,
         max_splits: int = 0, enough: float = 1.0, search_on: bool = True) -> Placement:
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
        ``precision``. The search starts at utilization ``ATLAS.pack_enough`` whatever
        this is.
    search_on : bool
        Whether more tries follow where the search ends below the utilization
        ``ATLAS_DENSITY.target`` (:func:`_search_on`).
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

    # Bracket from the utilization that is enough for the atlas with steps that double
    # each time, then bisect.
    d = full * np.sqrt(ATLAS.pack_enough)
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
    if search_on and (lo / full) ** 2 < ATLAS_DENSITY.target:
        lo, result = _search_on(lo, result, full, resolution, pad, cell, rotations, items, split_item, max_splits)
    return Placement(tuple(result), float(lo))


def _search_on(lo, result, full, resolution, pad, cell, rotations, items, split_item, max_splits):
    """More tries where the search ended below the target utilization.

    At each of ``ATLAS_DENSITY.levels`` above the target (densest first), on the
    search's position grid and then on one of half the cell, a packing restarted up to
    ``ATLAS_DENSITY.restarts`` times with the charts that fitted nowhere moved ahead
    (:func:`_attempt`); the first that fits wins. Where none does, the same tries on the
    search's grid at utilizations below the target, ``ATLAS_DENSITY.step_below`` apart,
    down to the density found: the first that fits and is denser wins. Returns the
    density and its pieces."""
    turns = np.array([_rotation(2 * np.pi * k / rotations) for k in range(rotations // 4)])
    tries = [(ATLAS_DENSITY.target + level, c) for c in sorted({cell, max(1, cell // 2)}, reverse=True)
             for level in ATLAS_DENSITY.levels]
    below = ATLAS_DENSITY.target - ATLAS_DENSITY.step_below
    while below > (lo / full) ** 2:
        tries.append((below, cell))
        below -= ATLAS_DENSITY.step_below
    for u, c in tries:
        d = full * np.sqrt(u + 1e-9)  # at least ``u``, whatever the rounding
        if d <= lo:
            continue
        pieces = _attempt(items, d, resolution, pad, c, turns, split_item, max_splits, ATLAS_DENSITY.restarts)
        if pieces is not None:
            return d, pieces
    return lo, result
