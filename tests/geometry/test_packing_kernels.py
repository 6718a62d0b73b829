"""The packer's compiled loops against the numpy expressions they stand for: masks as
runs (raster, turns, growth, cells, differences), the outline, the hull, the search."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial import ConvexHull, Delaunay

from atlas_checks import random_chart, rotation
from meshlab_vis.geometry import packing as pk
from meshlab_vis.geometry import packing_kernels as pkk
from meshlab_vis.geometry import uv_metrics as um
from meshlab_vis.geometry.atlas import build_atlas
from meshlab_vis.geometry.uv_raster import footprint


@pytest.mark.parametrize("pad, cell", [(0, 1), (2, 4)])
def test_quarter_turns_equal_a_fresh_raster(pad, cell):
    uv, tris = random_chart(5)
    edges = pk.boundary_edges(tris)
    mask, shift = pk.chart_mask(21.7 * uv, edges, pad, cell)
    assert mask.shape[0] % cell == 0 and mask.shape[1] % cell == 0
    *runs, sx0, sy0 = pkk.raster_runs(21.7 * uv, edges, pad, cell)
    np.testing.assert_array_equal(pkk.paint(*runs), mask)
    R = np.eye(2)
    for k in range(4):
        if k:
            R = pkk.QUARTER_TURN @ R
        *turned_runs, sx, sy = pkk.turn_frame(*runs, sx0, sy0, k)
        turned = pkk.paint(*turned_runs)
        points = 21.7 * uv @ R.T + (sx, sy)
        assert points.min() >= pad  # the turned frame keeps the padding
        fresh = footprint(points[edges[:, 0]], points[edges[:, 1]], turned.shape)
        if pad:
            fresh = ndimage.maximum_filter(fresh, size=2 * pad + 1, mode="constant", cval=False)
        np.testing.assert_array_equal(turned, fresh)
        blocks = turned.reshape(turned.shape[0] // cell, cell, turned.shape[1] // cell, cell)
        np.testing.assert_array_equal(pkk.paint(*pkk.cell_runs(*turned_runs, cell)), blocks.any(axis=(1, 3)))
        assert abs(np.linalg.det(R) - 1.0) < 1e-12


def test_outline_matches_unique_and_boundary_edges():
    """A part of a chart (some of its triangles, leaving holes and unused vertices): the
    compiled outline equals np.unique's vertices, boundary_edges mapped to them (as a set
    of directed edges), their vertices, and the triangles' area."""
    uv, tris = random_chart(4, n=40)
    part = tris[np.random.default_rng(1).permutation(tris.shape[0])[: 2 * tris.shape[0] // 3]]
    verts, edges, outline, area = pkk.triangles_outline(part, uv)
    ref_verts, local = np.unique(part, return_inverse=True)
    ref_edges = pk.boundary_edges(local.reshape(part.shape))
    np.testing.assert_array_equal(verts, ref_verts)
    assert sorted(map(tuple, edges.tolist())) == sorted(map(tuple, ref_edges.tolist()))
    np.testing.assert_array_equal(outline, ref_verts[np.unique(ref_edges)])
    assert area == pytest.approx(um.signed_uv_areas(uv, part).sum(), rel=1e-12)


def test_hull_is_scipys():
    rng = np.random.default_rng(11)
    for _ in range(50):
        points = rng.normal(size=(int(rng.integers(3, 40)), 2))
        hull, ref = pkk.convex_hull(points), ConvexHull(points).vertices
        np.testing.assert_array_equal(hull, np.roll(ref, -int(np.flatnonzero(ref == hull[0])[0])))


# --------------------------------------------------------------------------- packing: masks as runs
# The packer keeps every mask as runs of texels per row (see :mod:`meshlab_vis.geometry.packing_kernels`); these
# compare each run function with the numpy expression it stands for.


def _runs_of(mask: np.ndarray):
    """Runs of a bool mask, ``(start, lo, hi, w)`` as the packer keeps them (numpy)."""
    h, w = mask.shape
    d = np.diff(np.pad(mask.astype(np.int8), ((0, 0), (1, 1))), axis=1)
    rows_lo, lo = np.nonzero(d == 1)
    _, hi = np.nonzero(d == -1)
    start = np.concatenate([[0], np.cumsum(np.bincount(rows_lo, minlength=h))])
    return start.astype(np.int64), lo.astype(np.int64), (hi - 1).astype(np.int64), w


def _grown_footprint(points, edges, pad, shape):
    fresh = footprint(points[edges[:, 0]], points[edges[:, 1]], shape)
    return ndimage.maximum_filter(fresh, size=2 * pad + 1, mode="constant", cval=False) if pad else fresh


def _assert_raster_is_grown_footprint(points, edges, pad, cell):
    start, lo, hi, w, sx, sy = pkk.raster_runs(np.ascontiguousarray(points), edges, pad, cell)
    h = start.size - 1
    assert h % cell == 0 and w % cell == 0
    assert (np.diff(start) >= 0).all() and (lo <= hi).all()
    # Maximal runs: increasing, neither overlapping nor touching within a row.
    inner = np.ones(lo.size, bool)
    inner[start[:-1][start[:-1] < lo.size]] = False
    assert (lo[1:][inner[1:]] > hi[:-1][inner[1:]] + 1).all()
    fresh = _grown_footprint(points + (sx, sy), edges, pad, (h, w))
    np.testing.assert_array_equal(pkk.paint(start, lo, hi, w), fresh)


def test_run_raster_equals_the_grown_footprint_of_random_polygons():
    """Random parts of random triangulations (concave outlines, holes, several pieces),
    turned and scaled at random, and one whose vertices lie on a quarter-texel lattice
    (crossings on texel borders and centers): the runs paint exactly footprint + maximum
    filter, for pads 0 to 3 and cells 1, 2, 4."""
    rng = np.random.default_rng(21)
    for seed in range(24):
        uv, tris = random_chart(100 + seed, n=int(rng.integers(8, 60)))
        keep = rng.permutation(tris.shape[0])[: max(1, int(rng.uniform(0.4, 1.0) * tris.shape[0]))]
        edges = pk.boundary_edges(tris[keep])
        points = uv @ rotation(rng.uniform(0, 2 * np.pi)).T * rng.uniform(3.0, 60.0)
        _assert_raster_is_grown_footprint(points, edges, seed % 4, (1, 2, 4)[seed % 3])
    grid = np.stack(np.meshgrid(np.arange(6), np.arange(5)), axis=-1).reshape(-1, 2) * 2.25
    tris = Delaunay(grid + rng.normal(0, 1e-3, grid.shape)).simplices.astype(np.int64)
    edges = pk.boundary_edges(tris[rng.permutation(tris.shape[0])[: 2 * tris.shape[0] // 3]])
    for pad, cell in [(0, 1), (1, 2), (2, 4)]:
        _assert_raster_is_grown_footprint(grid, edges, pad, cell)


def test_run_raster_equals_the_grown_footprint_of_the_lod_charts(lod):
    """The LOD's packed charts at 1024 texels (their layout's own angles): exact."""
    atlas = build_atlas(lod)
    uv, fuv = atlas.mesh.UV, atlas.mesh.FUV
    for c in range(atlas.n_charts):
        tris = fuv[atlas.chart == c]
        verts, local = np.unique(tris, return_inverse=True)
        edges = pk.boundary_edges(local.reshape(tris.shape))
        _assert_raster_is_grown_footprint(uv[verts] * atlas.resolution, edges, 2, 4)


def test_run_turns_growth_cells_and_differences_match_numpy():
    """On random masks (noise at several densities, empty rows and columns): the turned
    runs are ``mask.T[:, ::-1]`` (and ``np.rot90``), the union of two rows their ``|``,
    the cells the blocks' ``any``, a row less another ``mask[r] & ~mask[q]``."""
    rng = np.random.default_rng(8)
    for density in (0.05, 0.3, 0.6, 0.95):
        for cell in (1, 2, 4):
            h, w = cell * rng.integers(1, 12, size=2)
            mask = rng.random((h, w)) < density
            mask[rng.integers(0, h)] = False
            runs = _runs_of(mask)
            np.testing.assert_array_equal(pkk.paint(*runs), mask)
            start, lo, hi, tw = pkk.quarter_turn(*runs)
            np.testing.assert_array_equal(pkk.paint(start, lo, hi, tw), mask.T[:, ::-1])
            np.testing.assert_array_equal(pkk.paint(*pkk.quarter_turn(start, lo, hi, tw)), mask[::-1, ::-1])
            np.testing.assert_array_equal(pkk.paint(*pkk.half_turn(*runs)), mask[::-1, ::-1])
            for k in range(4):
                np.testing.assert_array_equal(pkk.paint(*pkk.turned(*runs, k)), np.rot90(mask, k, axes=(1, 0)))
            padded = np.pad(mask, ((h, 2 * h), (0, 0)))
            for first, apart in ((0, 1), (-2, 1), (0, 2), (-3, 4), (1, 3)):
                rows = h + abs(first)
                both = padded[h + first:h + first + rows] | padded[h + first + apart:h + first + apart + rows]
                np.testing.assert_array_equal(pkk.paint(*pkk.pair_union(*runs[:3], first, apart, rows), w), both)
            blocks = mask.reshape(h // cell, cell, w // cell, cell).any(axis=(1, 3))
            np.testing.assert_array_equal(pkk.paint(*pkk.cell_runs(*runs, cell)), blocks)
            out_lo, out_hi = np.empty(w + 1, np.int64), np.empty(w + 1, np.int64)
            for r in range(h):
                for q in (r - 1, r + 1, int(rng.integers(0, h))):
                    n = pkk.row_minus(*runs[:3], r, q, out_lo, out_hi, 0)
                    got = np.zeros(w, bool)
                    for a, b in zip(out_lo[:n], out_hi[:n]):
                        assert not got[a:b + 1].any()
                        got[a:b + 1] = True
                    other = mask[q] if 0 <= q < h else np.zeros(w, bool)
                    np.testing.assert_array_equal(got, mask[r] & ~other)


def test_lowest_is_the_first_free_position_in_row_order():
    """Random occupancy of a cell grid (blocks and noise) and random masks: the row scan
    (jumps over occupied runs, rows too short skipped, the last obstacle tested first)
    finds the lowest, then leftmost position where the mask meets no occupied cell, as
    a brute force over every position does."""
    rng = np.random.default_rng(17)
    for trial in range(400):
        G = int(rng.integers(6, 30))
        occ = np.zeros((G, G), bool)
        for _ in range(int(rng.integers(0, 12))):
            y0, x0 = rng.integers(0, G, 2)
            occ[y0:y0 + rng.integers(1, G // 2), x0:x0 + rng.integers(1, G // 2)] = True
        occ |= rng.random((G, G)) < rng.choice([0.0, 0.02, 0.1])
        canvas = pk.Canvas(G, 1)
        canvas.cells[:] = occ
        for r in np.flatnonzero(occ.any(axis=1)):
            pkk.index_row(canvas.cells, *canvas.c_index, canvas.c_used, canvas.c_longest, r, 0, G)
        h, w = rng.integers(1, G // 2 + 2, 2)
        mask = rng.random((h, w)) < rng.choice([0.5, 0.9, 1.0, 1.0])
        mask[0, 0] = mask[-1, -1] = True
        start, lo, hi, _ = _runs_of(mask)
        got = pkk.lowest_fit(*canvas.c_index, canvas.c_used, canvas.c_longest, start, lo, hi, w,
                         G - h + 1, G * G)
        windows = np.lib.stride_tricks.sliding_window_view(occ, (h, w))
        free = np.flatnonzero(~(windows & mask).any(axis=(2, 3)).ravel())
        y, x = np.divmod(free, G - w + 1)
        assert got == (y[0] * G + x[0] if free.size else G * G), trial
    # A row found too short for one mask row while testing a position exactly fits the
    # (narrower) mask row that lands on it from the next position: that one is taken.
    occ = np.zeros((6, 6), bool)
    occ[0] = True
    occ[1, 3:] = True
    occ[2] = [True, True, False, False, True, True]
    canvas = pk.Canvas(6, 1)
    canvas.cells[:] = occ
    for r in range(3):
        pkk.index_row(canvas.cells, *canvas.c_index, canvas.c_used, canvas.c_longest, r, 0, 6)
    start, lo, hi, w = _runs_of(np.array([[True, True, False], [True, True, True]]))
    assert pkk.lowest_fit(*canvas.c_index, canvas.c_used, canvas.c_longest, start, lo, hi, w, 5, 36) == 2 * 6 + 2
