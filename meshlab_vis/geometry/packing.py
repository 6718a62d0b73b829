"""Packing charts into the unit square with a gutter given in texels.

Charts are packed at one texel density (texels per model unit, the same for every chart
so a texture has uniform detail), as column profiles: per texel column, the range of rows
the chart touches at all, grown by half the gutter on every side, so two packed charts
keep at least ``gutter`` empty texels between the texels they touch, and every chart
keeps half a gutter from the atlas border. Profiles are dropped onto a skyline (the
per-column height of what is packed so far) at the column offset and rotation that waste
the least area under them. The density is the largest, found by
bisection, at which everything fits in ``resolution x resolution``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import ndimage

from meshlab_vis.errors import OptionError

#: Utilization the density search starts from (most chart sets pack to 0.55..0.75).
_START_UTILIZATION = 0.62
#: Distance of a chart from its profile's frame beyond the padding (texels): keeps a
#: vertex off the texel boundary so rounding cannot push it into the padding.
_MARGIN = 1e-6


@dataclass(frozen=True)
class Placement:
    """Where every chart lands: ``texel = density * points @ rotation[c].T + offset[c]``.

    Attributes
    ----------
    rotation : (c, 2, 2) float
        Rotation (proper, det +1: the layout keeps its orientation) per chart.
    offset : (c, 2) float
        Translation in texels per chart.
    density : float
        Texels per model unit.
    """

    rotation: np.ndarray
    offset: np.ndarray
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


def column_profile(loop: np.ndarray, pad: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per texel column, the rows a closed polygon touches, grown by ``pad`` texels.

    The lowest and highest points of a polygon inside a column strip ``[c, c + 1]`` lie on
    its outline, so clipping every outline edge to the strips it crosses gives the exact
    touched range of every column without rasterizing the interior; growing the range by
    ``pad`` rows and ``pad`` columns is the Chebyshev dilation of the touched texels.

    Parameters
    ----------
    loop : (b, 2) float
        Polygon in texel units.
    pad : int

    Returns
    -------
    bottom, top : (w,) int64
        First row and one past the last row per column, in the frame where the padded
        profile starts at column 0 and row 0.
    shift : (2,) float
        Translation from ``loop`` to that frame.
    """
    shift = pad + _MARGIN - loop.min(axis=0)
    p = loop + shift
    q = np.roll(p, -1, axis=0)
    x0, x1 = np.minimum(p[:, 0], q[:, 0]), np.maximum(p[:, 0], q[:, 0])
    c0 = np.floor(x0).astype(np.int64)
    n = np.floor(x1).astype(np.int64) - c0 + 1
    edge = np.repeat(np.arange(p.shape[0]), n)
    col = c0[edge] + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    # The part of each edge inside its column strip, as an x range, and y at both ends.
    a = np.maximum(col, x0[edge])
    b = np.minimum(col + 1.0, x1[edge])
    dx = q[edge, 0] - p[edge, 0]
    slope = np.divide(q[edge, 1] - p[edge, 1], dx, out=np.zeros(edge.size), where=dx != 0)
    ya = p[edge, 1] + slope * (a - p[edge, 0])
    yb = p[edge, 1] + slope * (b - p[edge, 0])
    vertical = dx == 0
    ya = np.where(vertical, p[edge, 1], ya)
    yb = np.where(vertical, q[edge, 1], yb)
    width = int(col.max()) + 1 + pad
    low = np.full(width, np.iinfo(np.int64).max)
    high = np.full(width, -1)
    np.minimum.at(low, col, np.floor(np.minimum(ya, yb)).astype(np.int64))
    np.maximum.at(high, col, np.floor(np.maximum(ya, yb)).astype(np.int64))
    if pad > 0:
        window = 2 * pad + 1
        low = ndimage.minimum_filter1d(low, window, mode="constant", cval=np.iinfo(np.int64).max) - pad
        high = ndimage.maximum_filter1d(high, window, mode="constant", cval=-1) + pad
    return low.astype(np.int32), (high + 1).astype(np.int32), shift


def _drop(sky: np.ndarray, bottom: np.ndarray, top: np.ndarray, height: int, rule: str):
    """Best column for one profile on the skyline: (key, column, row, waste) or None.

    ``rule="waste"`` minimizes the area left empty under the chart plus its top row;
    ``rule="peak"`` the top row first, then the waste.
    """
    cols = bottom.size
    if cols > sky.size or top.max() > height:
        return None
    windows = sliding_window_view(sky, cols)
    y = np.maximum((windows - bottom[None, :]).max(axis=1), 0)
    # Area left empty under the chart: the holes the skyline gives up.
    waste = cols * y + bottom.sum() - windows.sum(axis=1)
    peak = y + top.max()
    fits = peak <= height
    if not fits.any():
        return None
    key = waste + peak if rule == "waste" else peak.astype(np.int64) * (height * sky.size + 1) + waste
    x = int(np.argmin(np.where(fits, key, np.iinfo(np.int64).max)))
    return int(key[x]), x, int(y[x]), int(waste[x])


def skyline_pack(profiles: list[list[tuple[np.ndarray, np.ndarray]]], width: int, height: int, *,
                 rule: str = "waste", lookahead: int = 1) -> tuple[np.ndarray, np.ndarray] | None:
    """Drop charts onto a skyline, each at its best column and variant.

    Parameters
    ----------
    profiles : list over charts of lists over variants (rotations) of (bottom, top)
        Column profiles from :func:`column_profile`, in packing order.
    width, height : int
        Size of the target in texels.
    rule : {"waste", "peak"}
        Placement rule of :func:`_drop`.
    lookahead : int
        The next this many charts compete for each placement; the one wasting the least
        area per own area goes first (1: strictly in order).

    Returns
    -------
    (variant, offset) : (c,) int64 and (c, 2) int64 (column, row) per chart, or None if
    it does not fit.
    """
    sky = np.zeros(width, dtype=np.int32)  # int32 halves the memory traffic of _drop
    n = len(profiles)
    variant = np.zeros(n, dtype=np.int64)
    offset = np.zeros((n, 2), dtype=np.int64)
    left = list(range(n))
    while left:
        best = None
        for c in left[:lookahead]:
            for v, (bottom, top) in enumerate(profiles[c]):
                drop = _drop(sky, bottom, top, height, rule)
                if drop is None:
                    continue
                key = drop[0] if lookahead == 1 else drop[3] / float((top - bottom).sum())
                if best is None or key < best[0]:
                    best = (key, c, v, drop[1], drop[2])
        if best is None:
            return None
        _, c, v, x, y0 = best
        top = profiles[c][v][1]
        sky[x:x + top.size] = np.maximum(sky[x:x + top.size], y0 + top)
        variant[c], offset[c] = v, (x, y0)
        left.remove(c)
    return variant, offset


#: Skyline rules tried at every density (the first that fits wins): strictly in order by
#: waste, and best-of-three by lowest top; neither dominates on every chart set.
PACK_RULES = (("waste", 1), ("peak", 3))


def _attempt(loops, bases, density, resolution, pad, rotations):
    profiles, shifts = [], []
    for loop, base in zip(loops, bases):
        options, chart_shifts = [], []
        for R in rotations:
            bottom, top, shift = column_profile(density * loop @ (R @ base).T, pad)
            options.append((bottom, top))
            chart_shifts.append(shift)
        profiles.append(options)
        shifts.append(chart_shifts)
    for rule, lookahead in PACK_RULES:
        packed = skyline_pack(profiles, resolution, resolution, rule=rule, lookahead=lookahead)
        if packed is not None:
            return packed, shifts
    return None, shifts


def pack(loops: list[np.ndarray], areas: np.ndarray, *, resolution: int, gutter: int,
         rotations: int = 4, precision: float = 0.005) -> Placement:
    """Pack chart outlines into a ``resolution``^2 texture at the largest common density.

    Parameters
    ----------
    loops : list of (b_i, 2) float
        Boundary polygon of each chart in model units (its UV layout at scale 1).
    areas : (c,) float
        UV area of each chart (model units squared).
    resolution, gutter : int
        Texture size and the least number of empty texels between charts.
    rotations : int
        Rotations tried per chart, evenly spaced, after aligning its minimum-area
        bounding rectangle.
    precision : float
        Relative precision of the density bisection.
    """
    if gutter < 0:
        raise OptionError(f"the gutter must be >= 0 texels, got {gutter}")
    pad = (gutter + 1) // 2
    bases = [min_area_rotation(loop) for loop in loops]
    turns = [_rotation(2 * np.pi * k / rotations) for k in range(rotations)]
    order = np.argsort(-np.asarray(areas), kind="stable")
    loops = [loops[i] for i in order]
    bases = [bases[i] for i in order]
    total = float(np.sum(areas))
    if not total > 0:
        raise OptionError("the charts have no area to pack")
    # Bracket the density from a typical utilization: a failed attempt costs a whole
    # packing, so start where most chart sets land and walk out by 10% steps.
    full = resolution / np.sqrt(total)
    d = full * np.sqrt(_START_UTILIZATION)
    result = None
    packed = _attempt(loops, bases, d, resolution, pad, turns)
    if packed[0] is not None:
        lo, result, hi = d, (d, packed), None
        while hi is None and lo < full:
            up = min(lo * 1.1, full)
            packed = _attempt(loops, bases, up, resolution, pad, turns)
            if packed[0] is None:
                hi = up
            else:
                lo, result = up, (up, packed)
        hi = hi or lo
    else:
        hi = d
        for _ in range(80):
            lo = hi * 0.9
            packed = _attempt(loops, bases, lo, resolution, pad, turns)
            if packed[0] is not None:
                result = (lo, packed)
                break
            hi = lo
    if result is None:
        raise OptionError(
            f"{len(loops)} charts do not fit in {resolution}x{resolution} texels with a "
            f"{gutter}-texel gutter; raise the resolution or lower the gutter"
        )
    while hi / lo > 1.0 + precision:
        mid = np.sqrt(lo * hi)
        packed = _attempt(loops, bases, mid, resolution, pad, turns)
        if packed[0] is not None:
            lo, result = mid, (mid, packed)
        else:
            hi = mid
    density, ((variant, offset), shifts) = result
    n = len(loops)
    rotation = np.empty((n, 2, 2))
    translation = np.empty((n, 2))
    for k in range(n):
        c = order[k]
        rotation[c] = turns[variant[k]] @ bases[k]
        translation[c] = shifts[k][variant[k]] + offset[k]
    return Placement(rotation, translation, float(density))
