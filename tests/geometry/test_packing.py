"""Packing: the rasterization it builds on, minimum-area alignment, the canvas's index
and occupancy, the density search."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from atlas_checks import random_chart, rotation
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry import packing as pk
from meshlab_vis.geometry import packing_kernels as pkk
from meshlab_vis.geometry.uv_raster import coverage, footprint, segments_fill, segments_outline


def _dense_touched(p: np.ndarray, q: np.ndarray, shape, samples: int = 4001) -> np.ndarray:
    t = np.linspace(0.0, 1.0, samples)[:, None, None]
    s = (p + t * (q - p)).reshape(-1, 2)
    out = np.zeros(shape, bool)
    out[np.floor(s[:, 1]).astype(int), np.floor(s[:, 0]).astype(int)] = True
    return out


def test_segment_outline_is_exactly_the_texels_a_segment_crosses():
    rng = np.random.default_rng(7)
    p, q = rng.uniform(0.0, 30.0, (40, 2)), rng.uniform(0.0, 30.0, (40, 2))
    # Dense samples find every crossed texel (and only those) up to a vanishing margin.
    dense = _dense_touched(p, q, (32, 32), samples=20001)
    np.testing.assert_array_equal(segments_outline(p, q, (32, 32)), dense)


def test_fill_matches_triangle_coverage_inside_the_outline():
    uv, tris = random_chart(3)
    pts = uv * 37.0 + 2.3
    e = pk.boundary_edges(tris)
    fill = segments_fill(pts[e[:, 0]], pts[e[:, 1]], (70, 120))
    np.testing.assert_array_equal(fill, coverage(pts, tris, (70, 120)) > 0)


def test_min_area_rotation_aligns_a_turned_rectangle():
    """Points filling a 3 x 1 rectangle turned by any angle: the rotation brings back
    its bounding box of area 3 (the minimum), wider than tall, without mirroring."""
    rng = np.random.default_rng(5)
    inside = np.vstack([[[0, 0], [3, 0], [3, 1], [0, 1]], rng.uniform(0, 1, (30, 2)) * [3, 1]])
    for angle in rng.uniform(-np.pi, np.pi, 20):
        R0 = rotation(angle)
        R = pk.min_area_rotation(inside @ R0.T + [5.0, -2.0])
        p = inside @ (R @ R0).T
        w, h = np.ptp(p, axis=0)
        assert w * h == pytest.approx(3.0, rel=1e-9) and w >= h
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    assert np.array_equal(pk.min_area_rotation(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])), np.eye(2))


def test_canvas_index_and_placement_match_the_occupancy():
    """After packing random charts, every indexed row of the cell grid holds the next
    occupied / next free cell of each column, the cells are the blocks' any, and the
    texels are exactly the union of the placed masks."""
    canvas = pk.Canvas(128, 4)
    rng = np.random.default_rng(2)
    union = np.zeros_like(canvas.texels)
    turns = np.eye(2)[None]
    for seed in range(12):
        uv, tris = random_chart(seed)
        edges = pk.boundary_edges(tris)
        points = uv * rng.uniform(6.0, 14.0)
        found = canvas.place(points, edges, turns, 2)
        assert found is not None
        t, k, x, y, shift = found
        placed = points @ (np.linalg.matrix_power(pkk.QUARTER_TURN, k) @ turns[t]).T + shift + (x, y)
        p, q = placed[edges[:, 0]], placed[edges[:, 1]]
        fresh = footprint(p, q, union.shape)
        fresh = ndimage.maximum_filter(fresh, size=5, mode="constant", cval=False)
        assert not (fresh & union).any()  # no overlap with the charts placed before
        union |= fresh
    np.testing.assert_array_equal(canvas.texels, union)
    cells, (nxt_occ, nxt_free) = canvas.cells, canvas.c_index
    blocks = canvas.texels.reshape(32, 4, 32, 4).any(axis=(1, 3))
    np.testing.assert_array_equal(cells, blocks)
    cols = np.arange(33)
    for r in np.flatnonzero(canvas.c_used):
        occ = np.append(np.flatnonzero(cells[r]), 32)
        free = np.append(np.flatnonzero(~cells[r]), 32)
        np.testing.assert_array_equal(nxt_occ[r], occ[np.searchsorted(occ, cols)])
        np.testing.assert_array_equal(nxt_free[r], free[np.searchsorted(free, cols)])
        edges = np.diff(np.concatenate([[0], (~cells[r]).astype(int), [0]]))
        runs = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
        assert canvas.c_longest[r] == (runs.max() if runs.size else 0)
    assert not cells[~canvas.c_used].any()


def test_rotations_must_be_quarter_turns():
    uv, tris = random_chart(1)
    with pytest.raises(OptionError, match="multiple of 4"):
        pk.pack([(uv, tris)], resolution=128, gutter=2, rotations=6)


def test_pack_enough_keeps_the_first_density_that_fits():
    """A unit square at 128 texels, gutter 2: the search starts at the density of 0.77
    utilization, where it fits; ``enough`` below that keeps exactly that density, the
    full search goes on to the largest that fits, to its precision: a side of 125
    texels (the grown mask adds a one-texel pad on each side and the texel the far edge
    ends in)."""
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    first = pk.pack([(uv, tris)], resolution=128, gutter=2, enough=0.5)
    full = pk.pack([(uv, tris)], resolution=128, gutter=2, precision=0.002)
    assert first.density == pytest.approx(128.0 * np.sqrt(0.77), rel=1e-12)
    assert 125.0 / 1.002 <= full.density <= 125.0
