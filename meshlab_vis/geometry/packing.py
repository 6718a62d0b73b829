"""Packing charts into the unit square with a gutter given in texels.

Charts are packed at one texel density (texels per model unit, the same for every chart
so a texture has uniform detail) as texel masks: every texel a chart touches (its
interior or its outline), grown by half the gutter (rounded up) in every direction, so
two charts whose grown masks do not overlap keep at least ``gutter`` empty texels between
the texels they touch, and every chart keeps half a gutter from the atlas border.

Charts go largest first, each to the lowest, then leftmost position where its mask
overlaps nothing packed so far (bottom-left fill), in whichever of the tried rotations
lands lowest; it may fill a hole under a chart packed earlier. Positions are searched on
a grid of ``cell`` texels: masks and occupancy are rounded up to whole cells and the
overlap of every position at once comes from FFT correlations (a chart is rasterized once
per angle; its quarter turns are exact turns of that raster); the chart then slides down
and left texel by texel as far as the exact occupancy allows. A chart that fits nowhere
is split into parts (a callback returns them; each keeps the chart's unfolding, so its
stretch does not change) that are packed in its place, up to ``max_splits`` splits. The
density is the largest found, by steps from a typical utilization and then bisection,
at which every chart fits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.fft as sfft
from numpy.lib.stride_tricks import sliding_window_view
from scipy import ndimage

from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.uv_raster import footprint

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
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = points[ConvexHull(points).vertices]
    except (QhullError, ValueError):  # collinear or too few points: keep as is
        return np.eye(2)
    edge = np.roll(hull, -1, axis=0) - hull
    angle = -np.arctan2(edge[:, 1], edge[:, 0])
    c, s = np.cos(angle), np.sin(angle)
    x = hull[:, 0][None, :] * c[:, None] - hull[:, 1][None, :] * s[:, None]
    y = hull[:, 0][None, :] * s[:, None] + hull[:, 1][None, :] * c[:, None]
    w = x.max(axis=1) - x.min(axis=1)
    h = y.max(axis=1) - y.min(axis=1)
    best = int(np.argmin(w * h))
    R = _rotation(angle[best])
    if h[best] > w[best]:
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
    """The texels a chart touches, grown by ``pad`` texels (Chebyshev), in its own frame.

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
    shift = pad + _MARGIN - points.min(axis=0)
    p = points + shift
    size = np.ceil(p.max(axis=0) + pad).astype(np.int64) + 1
    size = -(-size // multiple) * multiple
    mask = footprint(p[edges[:, 0]], p[edges[:, 1]], (int(size[1]), int(size[0])))
    if pad > 0:
        mask = ndimage.maximum_filter(mask, size=2 * pad + 1, mode="constant", cval=False)
    return mask, shift


def _cells(mask: np.ndarray, cell: int) -> np.ndarray:
    """Cells of ``cell`` x ``cell`` texels that hold any texel of ``mask`` (its sides a
    multiple of ``cell``)."""
    if cell == 1:
        return mask
    h, w = mask.shape
    return mask.reshape(h // cell, cell, w // cell, cell).any(axis=(1, 3))


def _free_run(occ: np.ndarray, mask: np.ndarray, x: int, y: int, reach: int, axis: int) -> int:
    """How many texels (up to ``reach``) ``mask`` at ``(x, y)`` can move toward lower
    row (axis 0) or column (axis 1) indices, every step overlapping nothing in ``occ``."""
    h, w = mask.shape
    if axis == 0:
        reach = min(reach, y)
        window = occ[y - reach:y + h, x:x + w]
        hits = (sliding_window_view(window, (h, w))[:, 0] & mask).any(axis=(1, 2))
    else:
        reach = min(reach, x)
        window = occ[y:y + h, x - reach:x + w]
        hits = (sliding_window_view(window, (h, w))[0] & mask).any(axis=(1, 2))
    # hits[i] is the overlap after moving reach - i texels; count free steps from i = reach - 1.
    steps = hits[:reach][::-1]
    return int(reach if not steps.any() else np.argmax(steps))


_QUARTER = np.array([[0.0, -1.0], [1.0, 0.0]])


def _quarter_turns(mask: np.ndarray, shift: np.ndarray, R: np.ndarray, cells: np.ndarray) -> list[tuple]:
    """A mask from :func:`chart_mask` and its cells (:func:`_cells`, the mask's sides a
    multiple of the cell) turned by 0, 90, 180 and 270 degrees, exactly (the texel and
    cell grids map onto themselves): ``(mask, shift, rotation, cells)`` each, with
    ``texel = density * uv @ rotation.T + shift`` in the turned mask's frame."""
    out = [(mask, shift, R, cells)]
    for _ in range(3):
        # (x, y) -> (h - y, x): texel (row r, column c) goes to (row c, column h - 1 - r).
        h = mask.shape[0]
        mask, shift, R = mask.T[:, ::-1], _QUARTER @ shift + (h, 0.0), _QUARTER @ R
        cells = cells.T[:, ::-1]
        out.append((mask, shift, R, cells))
    return out


class _Item:
    """A chart or part of one waiting to be packed: its vertices (rows of the chart's
    layout) and its outline as pairs of positions in ``verts``."""

    __slots__ = ("chart", "faces", "verts", "edges", "area", "base")

    def __init__(self, chart: int, faces: np.ndarray, uv: np.ndarray, tris: np.ndarray):
        self.chart = chart
        self.faces = faces
        t = tris[faces]
        self.verts, local = np.unique(t, return_inverse=True)
        self.edges = boundary_edges(local.reshape(t.shape))
        p = uv[t]
        self.area = 0.5 * float(np.abs((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                                       - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0])).sum())
        self.base = min_area_rotation(uv[self.verts[np.unique(self.edges)]])


class _Canvas:
    """Exact texel occupancy and its grid of cells (``resolution // cell`` per side; the
    texels beyond the last whole cell stay empty)."""

    def __init__(self, resolution: int, cell: int):
        self.cell = cell
        self.grid = resolution // cell
        size = self.grid * cell
        self.texels = np.zeros((size, size), bool)
        self.cells = np.zeros((self.grid, self.grid), np.float32)
        self.top = 0  # rows of cells at and above this one are empty

    def first_fit(self, masks: list[np.ndarray]) -> tuple[int, int, int] | None:
        """Lowest, then leftmost grid position over the cell masks: (which, column, row).

        ``masks`` holds quarter turns in fours (0, 90, 180, 270 degrees, as from
        :func:`_quarter_turns`). Overlaps are correlations of the occupancy with each
        mask; a mask turned by 180 degrees is the first one reversed, whose correlation
        is the convolution with the first one, so one spectrum serves both. Every
        position at or above ``top`` is free, so only the rows a mask reaches from below
        ``top`` are transformed (a circular correlation over that band wraps nothing).
        """
        G = self.grid
        base = [i for i in range(len(masks)) if i % 4 < 2
                and masks[i].shape[0] <= G and masks[i].shape[1] <= G]
        if not base:
            return None
        h_max = max(masks[i].shape[0] for i in base)
        band = min(G, sfft.next_fast_len(self.top + h_max, real=True))
        stack = np.zeros((len(base), band, G), np.float32)
        for j, i in enumerate(base):
            h, w = masks[i].shape
            stack[j, :h, :w] = masks[i]
        occupancy = sfft.rfft2(self.cells[:band])
        spectra = sfft.rfft2(stack)
        maps = sfft.irfft2(np.concatenate([occupancy * np.conj(spectra), occupancy * spectra]),
                           s=(band, G))
        best = None
        for j, i in enumerate(base):
            h, w = masks[i].shape
            rows, cols = min(G - h, self.top) + 1, G - w + 1
            # overlap(y, x) of the mask, and of it turned by 180 degrees: convolution
            # value at (y + h - 1, x + w - 1).
            for which, window in ((i, maps[j, :rows, :cols]),
                                  (i + 2, maps[len(base) + j, h - 1:h - 1 + rows, w - 1:])):
                free = (window < 0.5).ravel()
                k = int(free.argmax())  # row-major: the lowest row, then the leftmost column
                if free[k]:
                    key = (k // cols) * G + k % cols
                    if best is None or key < best[0]:
                        best = (key, which)
        if best is None:
            return None
        return best[1], best[0] % G, best[0] // G

    def fits(self, mask: np.ndarray, x: int, y: int) -> bool:
        h, w = mask.shape
        return not (self.texels[y:y + h, x:x + w] & mask).any()

    def slide(self, mask: np.ndarray, x: int, y: int) -> tuple[int, int]:
        """Move down, then left, texel by texel (up to two cells), while nothing is hit."""
        reach = 2 * self.cell
        y -= _free_run(self.texels, mask, x, y, reach, axis=0)
        x -= _free_run(self.texels, mask, x, y, reach, axis=1)
        return x, y

    def place(self, mask: np.ndarray, x: int, y: int) -> None:
        h, w = mask.shape
        self.texels[y:y + h, x:x + w] |= mask
        c = self.cell
        r0, r1, c0, c1 = y // c, -(-(y + h) // c), x // c, -(-(x + w) // c)
        block = self.texels[r0 * c:r1 * c, c0 * c:c1 * c]
        self.cells[r0:r1, c0:c1] = block.reshape(r1 - r0, c, c1 - c0, c).any(axis=(1, 3))
        self.top = max(self.top, r1)


def _find(canvas: _Canvas, item: _Item, points: np.ndarray, density: float, pad: int,
          turns: list[np.ndarray]):
    """Where ``item`` goes (bottom-left over ``turns`` and their quarter turns):
    ``(mask, shift, rotation, x, y)`` with ``(x, y)`` its mask's texel offset, or None."""
    options = []
    for turn in turns:
        R = turn @ item.base
        mask, shift = chart_mask(density * points @ R.T, item.edges, pad, canvas.cell)
        options.extend(_quarter_turns(mask, shift, R, _cells(mask, canvas.cell)))
    found = canvas.first_fit([option[3] for option in options])
    if found is None:
        return None
    k, X, Y = found
    mask, shift, R, _ = options[k]
    x, y = X * canvas.cell, Y * canvas.cell
    if not canvas.fits(mask, x, y):  # rounding in the correlation: refuse
        return None
    return mask, shift, R, x, y


def _attempt(items: list[_Item], uvs: list[np.ndarray], density: float, resolution: int,
             pad: int, cell: int, turns: list[np.ndarray], split, max_splits: int):
    """Pack every item at one density; the placed pieces, or None if some does not fit.
    An item that fits nowhere is split: ``split(item)`` returns its parts (fewer than two
    when it cannot split)."""
    canvas = _Canvas(resolution, cell)
    queue = sorted(items, key=lambda it: -it.area)
    pieces: list[Piece] = []
    splits = 0
    while queue:
        item = queue.pop(0)
        points = uvs[item.chart][item.verts]
        found = _find(canvas, item, points, density, pad, turns)
        if found is None:
            parts = split(item) if splits < max_splits else []
            if len(parts) < 2:
                return None
            splits += 1
            queue.extend(parts)
            queue.sort(key=lambda it: -it.area)
            continue
        mask, shift, R, x, y = found
        x, y = canvas.slide(mask, x, y)
        canvas.place(mask, x, y)
        pieces.append(Piece(item.chart, item.faces, R, shift + (x, y)))
    return pieces


def pack(charts: list[tuple[np.ndarray, np.ndarray]], *, resolution: int, gutter: int,
         rotations: int = 4, precision: float = 0.005, cell: int = 1,
         split: Callable[[int, np.ndarray], list[np.ndarray]] | None = None,
         max_splits: int = 0) -> Placement:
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
    turns = [_rotation(2 * np.pi * k / rotations) for k in range(rotations // 4)]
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
        return _attempt(items, uvs, d, resolution, pad, cell, turns, split_item, max_splits)

    # Bracket from a typical utilization with steps that double each time, then bisect.
    d = full * np.sqrt(_START_UTILIZATION)
    up, down = _STEP_UP, _STEP_DOWN
    lo = hi = None
    result = None
    while d > full * _SMALLEST:
        pieces = attempt(d)
        if pieces is not None:
            lo, result = d, pieces
            if hi is not None or d >= full:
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
