"""The UV rasterizer (geometry.uv_raster): row spans under each fill rule against a
per-sample test of that rule."""

import numpy as np
import pytest

from meshlab_vis.geometry.uv_raster import (TOP_LEFT, FillRule, barycentric_rule, coverage, ragged_range,
                                            span_counts, triangle_spans)


def _top_left_per_center(points, tris, shape):
    """The top-left rule tested at every texel center of every triangle: edge
    functions from each edge's lexicographically smaller end (so the two triangles of a
    shared edge compute negated values), a center on an edge counted by the triangle
    whose edge runs downward or horizontally left."""
    rows, cols = shape
    P = points[tris]
    area2 = ((P[:, 1, 0] - P[:, 0, 0]) * (P[:, 2, 1] - P[:, 0, 1])
             - (P[:, 1, 1] - P[:, 0, 1]) * (P[:, 2, 0] - P[:, 0, 0]))
    P = np.where((area2 < 0)[:, None, None], P[:, ::-1], P)[area2 != 0]
    x, y = np.meshgrid(np.arange(cols) + 0.5, np.arange(rows) + 0.5, indexing="xy")
    count = np.zeros(shape, np.int32)
    for t in P:
        inside = np.ones(shape, bool)
        for k in range(3):
            p, q = t[k], t[(k + 1) % 3]
            a, b = (q, p) if (p[0], p[1]) > (q[0], q[1]) else (p, q)
            sign = -1.0 if (p[0], p[1]) > (q[0], q[1]) else 1.0
            e = sign * ((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]))
            owns = (q[1] - p[1] < 0) or (q[1] == p[1] and q[0] - p[0] < 0)
            inside &= (e > 0) | ((e == 0) & owns)
        lo = np.clip(np.ceil(t.min(axis=0) - 0.5), 0, [cols, rows]).astype(int)
        hi = np.clip(np.floor(t.max(axis=0) - 0.5) + 1, 0, [cols, rows]).astype(int)
        box = np.zeros(shape, bool)
        box[lo[1]:hi[1], lo[0]:hi[0]] = True
        count += inside & box
    return count


@pytest.mark.parametrize("grid", [None, 2, 1])
def test_coverage_spans_equal_the_top_left_test_at_every_center(grid):
    """Random triangles, also with corners on texel centers, corners and half-texels
    (grid: centers on edges, shared edges through centers), either orientation."""
    rng = np.random.default_rng(11 if grid is None else grid)
    for _ in range(30):
        n = int(rng.integers(3, 30))
        if grid is None:
            points = rng.uniform(-2.0, 26.0, (n, 2))
        else:
            points = rng.integers(-2, 26 * grid, (n, 2)) / grid + (0.5 if grid == 1 else 0.0)
        tris = rng.integers(0, n, (int(rng.integers(1, 25)), 3))
        shape = (int(rng.integers(1, 25)), int(rng.integers(1, 25)))
        np.testing.assert_array_equal(coverage(points, tris, shape), _top_left_per_center(points, tris, shape))


def test_a_shared_edge_through_centers_counts_once():
    """Two triangles of a square split along a diagonal that passes through texel
    centers: every center of the square covered exactly once."""
    points = np.array([[0.0, 0.0], [8.0, 0.0], [8.0, 8.0], [0.0, 8.0]])
    for tris in ([[0, 1, 2], [0, 2, 3]], [[0, 1, 3], [1, 2, 3]]):
        count = coverage(points, np.array(tris), (8, 8))
        np.testing.assert_array_equal(count, 1)


def test_barycentric_spans_are_sorted_runs_of_the_samples_inside():
    rng = np.random.default_rng(4)
    tri = rng.uniform(0.0, 20.0, (12, 3, 2))
    spans = triangle_spans(tri, (0.25, 0.75), (20, 20), barycentric_rule(0.0))
    order = np.lexsort((spans.first, spans.row))
    np.testing.assert_array_equal(order, np.arange(order.size))
    assert (spans.length > 0).all()
    # Barycentrics at each span's first sample and their step reproduce the sample points.
    for s in range(spans.face.size):
        i = spans.first[s] + np.arange(spans.length[s])
        b12 = spans.bary_first[s] + np.outer(np.arange(spans.length[s]), spans.bary_step[s])
        b = np.column_stack([1.0 - b12.sum(axis=1), b12])
        np.testing.assert_allclose(b @ tri[spans.face[s]], np.column_stack([i + 0.25, np.full(i.size, spans.row[s] + 0.75)]),
                                   atol=1e-9)
        assert b.min() >= -1e-9
    # One owner: overlapping triangles share no sample.
    owned = triangle_spans(tri, (0.25, 0.75), (20, 20), barycentric_rule(0.0), one_owner=True)
    counts = span_counts(owned.row, owned.first, owned.first + owned.length, (20, 20))
    assert counts.max() == 1
    np.testing.assert_array_equal(counts > 0, span_counts(spans.row, spans.first, spans.first + spans.length,
                                                          (20, 20)) > 0)


def test_top_left_spans_carry_no_barycentrics_and_rules_are_checked():
    tri = np.array([[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]])
    spans = triangle_spans(tri, (0.5, 0.5), (4, 4), TOP_LEFT)
    # Centers on the hypotenuse (it runs up and left: not a top-left edge) stay out.
    assert spans.bary_first is None and spans.length.tolist() == [3, 2, 1]
    with pytest.raises(ValueError, match="fill rule"):
        FillRule("even_odd")


def test_ragged_range_and_span_counts():
    owner, at = ragged_range(np.array([2, 0, 3]))
    assert owner.tolist() == [0, 0, 2, 2, 2] and at.tolist() == [0, 1, 0, 1, 2]
    counts = span_counts(np.array([0, 0, 1]), np.array([0, 1, 2]), np.array([2, 3, 3]), (2, 3))
    assert counts.tolist() == [[1, 2, 1], [0, 0, 1]]
