"""UV distortion metrics against hand-made layouts with known distortion."""

from __future__ import annotations

import numpy as np
import pytest

from data_gen import flat_plane
from meshlab_vis.geometry import uv_metrics as um
from meshlab_vis.geometry.uv_raster import coverage
from meshlab_vis.mesh import as_mesh


def _square_with_uv(n: int, uv_fn):
    """Flat [-1, 1]^2 grid with UV = uv_fn(x, y) per vertex (shared corners, no seams)."""
    plane = flat_plane(n=n)
    return plane.V, plane.F, uv_fn(plane.V[:, :2]), plane.F.copy()


def test_identity_layout_is_ideal_everywhere():
    V, F, UV, FUV = _square_with_uv(4, lambda xy: (xy + 1.0) / 2.0)
    d = um.face_distortion(V, F, UV, FUV)
    for key in ("l2_stretch", "linf_stretch", "angle", "area"):
        np.testing.assert_allclose(d[key], 1.0, rtol=0, atol=1e-12)
    assert um.l2_stretch(V, F, UV, FUV) == pytest.approx(1.0, abs=1e-12)
    assert um.folded_faces(V, F, UV, FUV).size == 0
    assert um.utilization(UV, FUV) == pytest.approx(1.0, abs=1e-12)
    assert um.overlap_area(UV, FUV, 256) == 0.0
    # 1 model unit = half the texture: 128 texels per unit at 256.
    np.testing.assert_allclose(um.texel_density(V, F, UV, FUV, 256), 128.0, rtol=1e-12)
    assert um.seam_length(V, F, FUV) == 0.0


def test_anisotropic_scaling_has_the_analytic_stretch():
    # u = 2x, v = y (then shifted into the square): texture-to-surface singular values are
    # 1 and 1/2; the global scale sqrt(area ratio) = sqrt(2) normalizes them to
    # sqrt(2) and 1/sqrt(2).
    V, F, UV, FUV = _square_with_uv(3, lambda xy: np.column_stack([2.0 * xy[:, 0], xy[:, 1]]) * 0.2 + 0.5)
    d = um.face_distortion(V, F, UV, FUV)
    np.testing.assert_allclose(d["linf_stretch"], np.sqrt(2.0), rtol=1e-12)
    np.testing.assert_allclose(d["l2_stretch"], np.sqrt((2.0 + 0.5) / 2.0), rtol=1e-12)
    np.testing.assert_allclose(d["angle"], 2.0, rtol=1e-12)
    np.testing.assert_allclose(d["area"], 1.0, rtol=1e-12)
    assert um.l2_stretch(V, F, UV, FUV) == pytest.approx(np.sqrt(1.25), rel=1e-12)


def test_nonuniform_area_shows_in_area_distortion_not_in_angle():
    # Two separate squares, one scaled by 2 in UV: conformal everywhere, area off by 4.
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    V = np.concatenate([V, V + [2.0, 0.0, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    UV = np.concatenate([V[:4, :2] * 0.1, V[:4, :2] * 0.2 + 0.5])
    d = um.face_distortion(V, F, UV, F)
    np.testing.assert_allclose(d["angle"], 1.0, rtol=1e-12)
    # Areas 0.01 and 0.04 for 3D area 1 each: global ratio 0.025, so s = 0.4 and 1.6.
    np.testing.assert_allclose(d["area"], [2.5, 2.5, 1.6, 1.6], rtol=1e-12)
    # L2^2 = 1/s per face: the mean of 2.5 and 0.625.
    assert um.l2_stretch(V, F, UV, F) == pytest.approx(np.sqrt((2.5 + 0.625) / 2.0), rel=1e-12)


def test_a_fold_is_caught():
    V, F, UV, FUV = _square_with_uv(4, lambda xy: (xy + 1.0) / 2.0)
    # Push the center vertex past its neighbours: the faces around it flip.
    center = int(np.argmin(np.linalg.norm(V[:, :2], axis=1)))
    UV = UV.copy()
    UV[center] = [0.9, 0.52]
    folded = um.folded_faces(V, F, UV, FUV)
    assert folded.size > 0
    assert np.isin(folded, np.flatnonzero((F == center).any(axis=1))).all()
    assert um.overlap_area(UV, FUV, 512) > 0.01


def test_a_mirrored_chart_is_not_a_fold_but_is_clockwise():
    V, F, UV, FUV = _square_with_uv(3, lambda xy: (xy + 1.0) / 2.0)
    mirrored = UV * [-1.0, 1.0] + [1.0, 0.0]
    assert um.folded_faces(V, F, mirrored, FUV).size == 0
    assert um.clockwise_faces(mirrored, FUV).size == F.shape[0]
    assert um.uv_charts(FUV).max() == 0


def test_an_overlap_is_measured():
    # Two unit squares of UV side 0.5 overlapping on [0.25, 0.5]^2: area 1/16 exactly on
    # a grid whose texel edges fall on 0.25 and 0.5.
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    V = np.concatenate([quad, quad + [3.0, 0.0, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    UV = np.concatenate([quad[:, :2] * 0.5, quad[:, :2] * 0.5 + 0.25])
    assert um.folded_faces(V, F, UV, F).size == 0
    assert um.overlap_area(UV, F, 1024) == pytest.approx(1.0 / 16.0, abs=1e-12)
    assert um.utilization(UV, F) == pytest.approx(0.5, abs=1e-12)


def test_shared_edges_are_not_overlaps():
    # A fine grid whose diagonals pass exactly through texel centers.
    V, F, UV, FUV = _square_with_uv(8, lambda xy: (xy + 1.0) / 2.0)
    count = coverage(UV * 64, FUV, (64, 64))
    assert count.min() == 1 and count.max() == 1


def test_seam_length_of_a_cut_square():
    plane = flat_plane(n=1)  # two triangles sharing the diagonal of [-1, 1]^2
    UV = np.array([[0, 0], [0.4, 0], [0.4, 0.4], [0.5, 0.5], [0.9, 0.9], [0.5, 0.9]], float)
    FUV = np.array([[0, 1, 2], [3, 4, 5]])
    assert um.seam_edges(plane.F, FUV).shape == (1, 2)
    assert um.seam_length(plane.V, plane.F, FUV) == pytest.approx(2.0 * np.sqrt(2.0), rel=1e-12)


def test_loop_self_intersection():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    assert not um.loop_self_intersects(square, np.arange(4))
    bowtie = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)
    assert um.loop_self_intersects(bowtie, np.arange(4))
    # A C-shaped polygon is simple even though its bounding boxes overlap.
    c_shape = np.array([[0, 0], [3, 0], [3, 1], [1, 1], [1, 2], [3, 2], [3, 3], [0, 3]], float)
    assert not um.loop_self_intersects(c_shape, np.arange(8))


def test_many_loops_self_intersection_equals_all_pairs():
    rng = np.random.default_rng(3)
    loops, start, expected, points = [], [0], [], []
    offset = 0
    for trial in range(200):
        n = int(rng.integers(3, 16))
        # Star-shaped (simple) polygons, random (often crossing) ones, and snapped ones
        # (touching and collinear edges).
        angle = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
        p = np.column_stack([np.cos(angle), np.sin(angle)]) * rng.uniform(0.5, 1.5, (n, 1))
        if trial % 3 == 1:
            p = rng.uniform(0.0, 1.0, (n, 2))
        if trial % 4 == 2:
            p = np.round(p * 3.0) / 3.0
        points.append(p)
        loops.append(np.arange(n) + offset)
        start.append(start[-1] + n)
        offset += n
        expected.append(_crosses_all_pairs(p))
    got = um.loops_self_intersect(np.concatenate(points), np.concatenate(loops), np.array(start))
    np.testing.assert_array_equal(got, expected)
    assert 20 < sum(expected) < 180  # both kinds are tested


def _crosses_all_pairs(p: np.ndarray) -> bool:
    """Every pair of non-adjacent edges of the closed polyline through ``p``."""
    n = len(p)
    if n < 4:
        return False

    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            a, b, c, d = p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]
            boxes = (min(a[0], b[0]) <= max(c[0], d[0]) and min(c[0], d[0]) <= max(a[0], b[0])
                     and min(a[1], b[1]) <= max(c[1], d[1]) and min(c[1], d[1]) <= max(a[1], b[1]))
            if boxes and orient(a, b, c) * orient(a, b, d) <= 0 and orient(c, d, a) * orient(c, d, b) <= 0:
                return True
    return False


def test_texel_density_spread_and_report():
    V, F, UV, FUV = _square_with_uv(4, lambda xy: (xy + 1.0) / 2.0)
    report = um.uv_report(as_mesh(V, F, UV=UV, FUV=FUV), resolution=128)
    assert report["texel_density_spread"] == pytest.approx(1.0, abs=1e-12)
    assert report["l2_stretch"] == pytest.approx(1.0, abs=1e-12)
    assert report["folded_faces"] == 0 and report["overlap_area"] == 0.0
    assert report["uv_in_unit_square"]


def test_weighted_percentile():
    values = np.array([1.0, 2.0, 3.0, 4.0])
    weights = np.array([1.0, 1.0, 1.0, 7.0])
    assert um.weighted_percentile(values, weights, 50.0) == 4.0
    assert um.weighted_percentile(values, weights, 20.0) == 2.0
