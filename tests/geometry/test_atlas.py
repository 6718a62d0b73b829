"""Disk unfoldings and atlases: analytic truth, validity on the bunny, packing, bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial import ConvexHull, Delaunay

from data_gen import bunny_path, flat_plane
from data_gen.uv_shapes import closed_cylinder, cut_cylinder, hemisphere
from meshlab_vis.errors import MeshError, OptionError
from meshlab_vis.geometry import packing as pk
from meshlab_vis.geometry import parametrize as pz
from meshlab_vis.geometry import uv_metrics as um
from meshlab_vis.geometry.atlas import ATLAS_METHODS, build_atlas
from meshlab_vis.geometry.uv_raster import coverage, footprint, segments_fill, segments_outline
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import as_mesh

#: Supersampling of the independent gutter check (texel touched = any subsample covered).
SUPERSAMPLE = 2


@pytest.fixture(scope="module")
def bunny():
    return load_mesh(bunny_path())


@pytest.fixture(scope="module")
def lod(bunny):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(bunny.V, bunny.F.astype(np.int32)))
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=500, preservenormal=True,
                                                preservetopology=True)
    m = ms.current_mesh()
    return as_mesh(m.vertex_matrix(), m.face_matrix())


def touched_texels(atlas) -> np.ndarray:
    """Chart id per texel (-1 empty), from supersampled coverage, independent of the
    packer; raises if two charts touch one texel."""
    res, ss = atlas.resolution, SUPERSAMPLE
    label = np.full((res, res), -1, dtype=np.int64)
    uv, fuv = atlas.mesh.UV, atlas.mesh.FUV
    for c in range(atlas.n_charts):
        tri = fuv[atlas.chart == c]
        pts = uv[np.unique(tri)] * res
        lo = np.maximum(np.floor(pts.min(axis=0)).astype(int) - 1, 0)
        hi = np.minimum(np.ceil(pts.max(axis=0)).astype(int) + 1, res)
        shape = ((hi[1] - lo[1]) * ss, (hi[0] - lo[0]) * ss)
        cov = coverage((uv * res - lo) * ss, tri, shape) > 0
        cov = cov.reshape(shape[0] // ss, ss, shape[1] // ss, ss).any(axis=(1, 3))
        window = label[lo[1]:hi[1], lo[0]:hi[0]]
        assert not (cov & (window >= 0)).any(), f"chart {c} shares texels with another chart"
        window[cov] = c
    return label


def assert_valid_atlas(atlas, mesh):
    """Same mesh, every face in a chart, UVs finite in [0, 1], CCW, no overlap, gutter."""
    out = atlas.mesh
    np.testing.assert_array_equal(out.V, mesh.V)
    np.testing.assert_array_equal(out.F, mesh.F)
    assert np.isfinite(out.UV).all()
    assert out.UV.min() >= 0.0 and out.UV.max() <= 1.0
    assert atlas.chart.shape == (mesh.n_faces,)
    assert atlas.chart.min() == 0 and atlas.chart.max() == atlas.n_charts - 1
    assert um.folded_faces(out.V, out.F, out.UV, out.FUV).size == 0
    assert um.clockwise_faces(out.UV, out.FUV).size == 0
    assert um.overlap_area(out.UV, out.FUV, atlas.resolution) == 0.0
    label = touched_texels(atlas)
    # Another chart within Chebyshev distance g of a touched texel shows up as a different
    # extreme label in the (2g+1)^2 window around it.
    size = 2 * atlas.gutter + 1
    high = ndimage.maximum_filter(label, size=size, mode="constant", cval=-1)
    low = ndimage.minimum_filter(np.where(label >= 0, label, atlas.n_charts), size=size,
                                 mode="constant", cval=atlas.n_charts)
    touched = label >= 0
    assert (high[touched] == label[touched]).all(), f"charts closer than {atlas.gutter} texels"
    assert (low[touched] == label[touched]).all(), f"charts closer than {atlas.gutter} texels"


# --------------------------------------------------------------------------- disk maps


def test_cut_cylinder_unrolls_isometrically():
    mesh = cut_cylinder(n_around=24, n_along=6)
    for method in ("lscm", "lscm-free", "slim"):
        uv = pz.unfold(mesh.V, mesh.F, method)
        d = um.face_distortion(mesh.V, mesh.F, uv, mesh.F)
        np.testing.assert_allclose(d["l2_stretch"], 1.0, atol=1e-6, err_msg=method)
        np.testing.assert_allclose(d["angle"], 1.0, atol=1e-5, err_msg=method)
    # Up to one scale, the unrolled width is the polygon's perimeter and the height 2.
    uv = pz.unfold(mesh.V, mesh.F, "slim")
    edge = np.linalg.norm(uv[mesh.F[:, 1]] - uv[mesh.F[:, 0]], axis=1)
    edge3 = np.linalg.norm(mesh.V[mesh.F[:, 1]] - mesh.V[mesh.F[:, 0]], axis=1)
    np.testing.assert_allclose(edge / edge3, 1.0, atol=1e-4)


def test_flat_square_unfolds_with_stretch_exactly_one():
    plane = flat_plane(n=6)
    for method in ("lscm", "lscm-free", "harmonic-square", "slim"):
        uv = pz.unfold(plane.V, plane.F, method)
        assert um.l2_stretch(plane.V, plane.F, uv, plane.F) == pytest.approx(1.0, abs=1e-9), method


def test_slim_steps_are_slims_iterations_and_lower_the_stretch():
    mesh = hemisphere(subdivisions=3)
    start = pz.harmonic(mesh.V, mesh.F, weights="uniform")
    steps = pz.slim_steps(mesh.V, mesh.F, start)
    stretch = [um.l2_stretch(mesh.V, mesh.F, start, mesh.F)]
    for k in range(1, 4):
        uv = next(steps)
        np.testing.assert_array_equal(uv, pz.slim(mesh.V, mesh.F, start, iterations=k))
        stretch.append(um.l2_stretch(mesh.V, mesh.F, uv, mesh.F))
    assert all(b < a for a, b in zip(stretch, stretch[1:])), stretch
    with pytest.raises(MeshError, match="flip-free"):
        pz.slim_steps(mesh.V, mesh.F, start * np.array([1.0, -1.0]))


@pytest.mark.parametrize("weights", ["cotangent", "uniform"])
def test_hemisphere_harmonic_map_is_flip_free(weights):
    mesh = hemisphere(subdivisions=3)
    uv = pz.harmonic(mesh.V, mesh.F, weights=weights)
    assert (um.signed_uv_areas(uv, mesh.F) > 0).all()
    loop = pz.boundary_loop(mesh.F)
    radius = np.linalg.norm(uv[loop], axis=1)
    np.testing.assert_allclose(radius, radius[0], rtol=1e-12)  # boundary on a circle
    # The circle keeps the boundary's 3D length.
    perimeter = np.linalg.norm(mesh.V[np.roll(loop, -1)] - mesh.V[loop], axis=1).sum()
    assert radius[0] == pytest.approx(perimeter / (2 * np.pi), rel=1e-12)


def test_square_boundary_puts_corners_at_quarters():
    mesh = hemisphere(subdivisions=2)
    uv = pz.harmonic(mesh.V, mesh.F, boundary="square")
    loop = pz.boundary_loop(mesh.F)
    side = uv[loop].max(axis=0) - uv[loop].min(axis=0)
    np.testing.assert_allclose(side, side[0], rtol=1e-12)
    on_edge = np.isclose(uv[loop], uv[loop].min(axis=0)) | np.isclose(uv[loop], uv[loop].max(axis=0))
    assert on_edge.any(axis=1).all()
    assert (um.signed_uv_areas(uv, mesh.F) > 0).all()


def test_lscm_is_flip_free_and_nearly_conformal_on_a_hemisphere():
    mesh = hemisphere(subdivisions=3)
    uv = pz.lscm(mesh.V, mesh.F)
    assert (um.signed_uv_areas(uv, mesh.F) > 0).all()
    angle = um.face_distortion(mesh.V, mesh.F, uv, mesh.F)["angle"]
    assert np.median(angle) < 1.1


def test_lscm_of_many_disks_equals_libigls_per_disk_on_every_path(monkeypatch):
    meshes = [hemisphere(subdivisions=1), hemisphere(subdivisions=3), cut_cylinder(n_around=24, n_along=6),
              hemisphere(subdivisions=2), cut_cylinder(n_around=6, n_along=2)]
    sizes = sorted(m.n_vertices for m in meshes)
    # Thresholds that send the two smallest disks to the dense solves, the next two to
    # the block-diagonal sparse solve and the largest to libigl.
    monkeypatch.setattr(pz, "ATLAS", dataclasses.replace(pz.ATLAS, lscm_dense_vertices=sizes[1],
                                                         lscm_batch_vertices=sizes[3]))
    uvs = pz.lscm_charts([(m.V, m.F, pz.boundary_loop(m.F)) for m in meshes])
    for mesh, uv in zip(meshes, uvs):
        np.testing.assert_allclose(uv, pz.lscm(mesh.V, mesh.F), atol=1e-9)


def test_lscm_of_many_disks_marks_only_the_unusable_one():
    good = hemisphere(subdivisions=1)
    bad = cut_cylinder(n_around=6, n_along=2)
    V = bad.V.copy()
    V[bad.F[0, 1]] = V[bad.F[0, 0]]  # a zero-area triangle: infinite cotangent weights
    uvs = pz.lscm_charts([(good.V, good.F, pz.boundary_loop(good.F)), (V, bad.F, pz.boundary_loop(bad.F)),
                          (good.V, good.F, pz.boundary_loop(good.F))])
    assert uvs[1] is None
    for uv in (uvs[0], uvs[2]):
        np.testing.assert_allclose(uv, pz.lscm(good.V, good.F), atol=1e-9)


def test_closed_surface_cannot_be_one_disk():
    with pytest.raises(MeshError, match="no boundary"):
        pz.boundary_loop(_tetra()[1])


def _tetra():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return V, F


# --------------------------------------------------------------------------- atlases


def test_lod_atlas_is_valid_and_low_stretch(lod):
    atlas = build_atlas(lod)
    assert_valid_atlas(atlas, lod)
    out = atlas.mesh
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) <= 1.02
    assert um.utilization(out.UV, out.FUV) >= 0.75


@pytest.mark.parametrize("method", [m for m in ATLAS_METHODS if m != "auto"])
def test_every_method_gives_a_valid_atlas(lod, method):
    assert_valid_atlas(build_atlas(lod, method=method, resolution=256, gutter=2), lod)


def test_full_bunny_atlas_is_valid(bunny):
    atlas = build_atlas(bunny)
    assert_valid_atlas(atlas, bunny)
    out = atlas.mesh
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) <= 1.02
    assert um.utilization(out.UV, out.FUV) >= 0.75


def test_flat_square_atlas_is_one_isometric_chart():
    plane = flat_plane(n=8)
    atlas = build_atlas(plane, resolution=256, gutter=4)
    assert atlas.n_charts == 1
    out = atlas.mesh
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) == pytest.approx(1.0, abs=1e-9)
    assert_valid_atlas(atlas, plane)


def test_closed_cylinder_is_cut_into_disks():
    mesh = closed_cylinder(n_around=32, n_along=8)
    atlas = build_atlas(mesh, resolution=256, gutter=2)
    assert atlas.n_charts >= 2
    assert_valid_atlas(atlas, mesh)
    out = atlas.mesh
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) == pytest.approx(1.0, abs=1e-3)


# --------------------------------------------------------------------------- packing


def _dense_touched(p: np.ndarray, q: np.ndarray, shape, samples: int = 4001) -> np.ndarray:
    t = np.linspace(0.0, 1.0, samples)[:, None, None]
    s = (p + t * (q - p)).reshape(-1, 2)
    out = np.zeros(shape, bool)
    out[np.floor(s[:, 1]).astype(int), np.floor(s[:, 0]).astype(int)] = True
    return out


def _random_chart(seed: int, n: int = 14):
    """A Delaunay triangulation of random points, counter-clockwise, (uv, tris)."""
    rng = np.random.default_rng(seed)
    uv = rng.uniform(0.0, 1.0, (n, 2)) * [3.0, 1.7]
    tris = Delaunay(uv).simplices.astype(np.int64)
    flip = um.signed_uv_areas(uv, tris) < 0
    tris[flip] = tris[flip][:, ::-1]
    return uv, tris


def test_segment_outline_is_exactly_the_texels_a_segment_crosses():
    rng = np.random.default_rng(7)
    p, q = rng.uniform(0.0, 30.0, (40, 2)), rng.uniform(0.0, 30.0, (40, 2))
    # Dense samples find every crossed texel (and only those) up to a vanishing margin.
    dense = _dense_touched(p, q, (32, 32), samples=20001)
    np.testing.assert_array_equal(segments_outline(p, q, (32, 32)), dense)


def test_fill_matches_triangle_coverage_inside_the_outline():
    uv, tris = _random_chart(3)
    pts = uv * 37.0 + 2.3
    e = pk.boundary_edges(tris)
    fill = segments_fill(pts[e[:, 0]], pts[e[:, 1]], (70, 120))
    np.testing.assert_array_equal(fill, coverage(pts, tris, (70, 120)) > 0)


@pytest.mark.parametrize("pad, cell", [(0, 1), (2, 4)])
def test_quarter_turns_equal_a_fresh_raster(pad, cell):
    uv, tris = _random_chart(5)
    edges = pk.boundary_edges(tris)
    mask, shift = pk.chart_mask(21.7 * uv, edges, pad, cell)
    assert mask.shape[0] % cell == 0 and mask.shape[1] % cell == 0
    *runs, sx0, sy0 = pk._raster(21.7 * uv, edges, pad, cell)
    np.testing.assert_array_equal(pk._paint(*runs), mask)
    R = np.eye(2)
    for k in range(4):
        if k:
            R = pk._QUARTER @ R
        *turned_runs, sx, sy = pk._turn_frame(*runs, sx0, sy0, k)
        turned = pk._paint(*turned_runs)
        points = 21.7 * uv @ R.T + (sx, sy)
        assert points.min() >= pad  # the turned frame keeps the padding
        fresh = footprint(points[edges[:, 0]], points[edges[:, 1]], turned.shape)
        if pad:
            fresh = ndimage.maximum_filter(fresh, size=2 * pad + 1, mode="constant", cval=False)
        np.testing.assert_array_equal(turned, fresh)
        blocks = turned.reshape(turned.shape[0] // cell, cell, turned.shape[1] // cell, cell)
        np.testing.assert_array_equal(pk._paint(*pk._cells(*turned_runs, cell)), blocks.any(axis=(1, 3)))
        assert abs(np.linalg.det(R) - 1.0) < 1e-12


def test_outline_matches_unique_and_boundary_edges():
    """A part of a chart (some of its triangles, leaving holes and unused vertices): the
    compiled outline equals np.unique's vertices, boundary_edges mapped to them (as a set
    of directed edges), their vertices, and the triangles' area."""
    uv, tris = _random_chart(4, n=40)
    part = tris[np.random.default_rng(1).permutation(tris.shape[0])[: 2 * tris.shape[0] // 3]]
    verts, edges, outline, area = pk._outline(part, uv)
    ref_verts, local = np.unique(part, return_inverse=True)
    ref_edges = pk.boundary_edges(local.reshape(part.shape))
    np.testing.assert_array_equal(verts, ref_verts)
    assert sorted(map(tuple, edges.tolist())) == sorted(map(tuple, ref_edges.tolist()))
    np.testing.assert_array_equal(outline, ref_verts[np.unique(ref_edges)])
    assert area == pytest.approx(um.signed_uv_areas(uv, part).sum(), rel=1e-12)


def test_min_area_rotation_aligns_a_turned_rectangle():
    """Points filling a 3 x 1 rectangle turned by any angle: the rotation brings back
    its bounding box of area 3 (the minimum), wider than tall, without mirroring."""
    rng = np.random.default_rng(5)
    inside = np.vstack([[[0, 0], [3, 0], [3, 1], [0, 1]], rng.uniform(0, 1, (30, 2)) * [3, 1]])
    for angle in rng.uniform(-np.pi, np.pi, 20):
        R0 = pk._rotation(angle)
        R = pk.min_area_rotation(inside @ R0.T + [5.0, -2.0])
        p = inside @ (R @ R0).T
        w, h = np.ptp(p, axis=0)
        assert w * h == pytest.approx(3.0, rel=1e-9) and w >= h
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    assert np.array_equal(pk.min_area_rotation(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])), np.eye(2))


def test_hull_is_scipys():
    rng = np.random.default_rng(11)
    for _ in range(50):
        points = rng.normal(size=(int(rng.integers(3, 40)), 2))
        hull, ref = pk._hull(points), ConvexHull(points).vertices
        np.testing.assert_array_equal(hull, np.roll(ref, -int(np.flatnonzero(ref == hull[0])[0])))


def test_canvas_index_and_placement_match_the_occupancy():
    """After packing random charts, every indexed row of the cell grid holds the next
    occupied / next free cell of each column, the cells are the blocks' any, and the
    texels are exactly the union of the placed masks."""
    canvas = pk._Canvas(128, 4)
    rng = np.random.default_rng(2)
    union = np.zeros_like(canvas.texels)
    turns = np.eye(2)[None]
    for seed in range(12):
        uv, tris = _random_chart(seed)
        edges = pk.boundary_edges(tris)
        points = uv * rng.uniform(6.0, 14.0)
        found = canvas.place(points, edges, turns, 2)
        assert found is not None
        t, k, x, y, shift = found
        placed = points @ (np.linalg.matrix_power(pk._QUARTER, k) @ turns[t]).T + shift + (x, y)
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


def test_a_long_strip_is_split_to_fill_the_square():
    plane = flat_plane(n=16)
    strip = as_mesh(plane.V * [8.0, 0.5, 1.0], plane.F)  # 16 x 1
    # Packed whole, a 16:1 strip covers at most 1/16 of a square.
    uv = strip.V[:, :2] - strip.V[:, :2].min(axis=0)
    whole = pk.pack([(uv, strip.F)], resolution=256, gutter=2, max_splits=0)
    assert whole.density**2 * 16.0 / 256**2 < 1.0 / 16
    atlas = build_atlas(strip, resolution=256, gutter=2)
    assert atlas.n_charts > 4
    assert_valid_atlas(atlas, strip)
    out = atlas.mesh
    assert um.utilization(out.UV, out.FUV) > 0.6
    # Parts keep the strip's own (isometric) unfolding.
    assert um.l2_stretch(out.V, out.F, out.UV, out.FUV) == pytest.approx(1.0, abs=1e-9)


def test_rotations_must_be_quarter_turns():
    uv, tris = _random_chart(1)
    with pytest.raises(OptionError, match="multiple of 4"):
        pk.pack([(uv, tris)], resolution=128, gutter=2, rotations=6)


# --------------------------------------------------------------------------- bad input


def _bowtie_and_fin():
    """Two triangles meeting at one vertex (non-manifold vertex) and three faces on one
    edge (non-manifold edge)."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0],
                  [0.5, 0.5, 1.0], [0.5, 0.5, -1.0]], float)
    F = np.array([[0, 1, 2], [0, 3, 4], [1, 2, 5], [2, 1, 6]])
    return V, F


@pytest.mark.parametrize("case", ["nonmanifold", "zero_area", "isolated_vertex", "duplicate",
                                  "components", "single"])
def test_bad_input_gives_a_valid_atlas(case):
    plane = flat_plane(n=3)
    V, F = plane.V, plane.F
    if case == "nonmanifold":
        V, F = _bowtie_and_fin()
    elif case == "zero_area":
        # A sliver with three distinct but collinear vertices, glued to the grid.
        V = np.concatenate([V, [[0.0, -1.0, 0.0]]])
        F = np.concatenate([F, [[0, 1, V.shape[0] - 1]]])
    elif case == "isolated_vertex":
        V = np.concatenate([V, [[5.0, 5.0, 5.0]]])
    elif case == "duplicate":
        F = np.concatenate([F, F[:3], F[3:5, ::-1]])
    elif case == "components":
        V = np.concatenate([V, V + [3.0, 0.0, 0.0], hemisphere(1).V + [0, 4.0, 0]])
        F = np.concatenate([F, F + plane.n_vertices, hemisphere(1).F + 2 * plane.n_vertices])
    elif case == "single":
        V, F = V[[0, 1, 4]], np.array([[0, 1, 2]])
    mesh = as_mesh(V, F)
    atlas = build_atlas(mesh, resolution=128, gutter=2)
    assert_valid_atlas(atlas, mesh)


def test_isolated_zero_area_face_is_named():
    plane = flat_plane(n=2)
    V = np.concatenate([plane.V, [[5, 5, 5], [6, 6, 6], [7, 7, 7]]])
    F = np.concatenate([plane.F, [[plane.n_vertices, plane.n_vertices + 1, plane.n_vertices + 2]]])
    with pytest.raises(MeshError, match=rf"\[{plane.n_faces}\]"):
        build_atlas(as_mesh(V, F))


@pytest.mark.parametrize("kwargs", [{"method": "nope"}, {"resolution": 4}, {"gutter": -1},
                                    {"gutter": 500}])
def test_bad_options_are_refused(kwargs):
    with pytest.raises(OptionError):
        build_atlas(flat_plane(n=2), **kwargs)


def test_the_gutter_check_catches_charts_too_close():
    plane = flat_plane(n=2)
    mesh = as_mesh(np.concatenate([plane.V, plane.V + [3.0, 0, 0]]),
                   np.concatenate([plane.F, plane.F + plane.n_vertices]))
    atlas = build_atlas(mesh, resolution=128, gutter=4)
    assert_valid_atlas(atlas, mesh)
    # The two squares laid out by hand, 32 texels wide on texel borders, `gap` empty
    # texel columns apart: 2 must be refused, 4 (the gutter) accepted.
    square = (plane.V[:, :2] + 1.0) / 2.0 * 32 / 128
    for gap, ok in ((2, False), (4, True)):
        uv = np.concatenate([square + 8 / 128, square + [(40 + gap) / 128, 8 / 128]])
        layout = dataclasses.replace(atlas, mesh=atlas.mesh.replace(UV=uv, FUV=mesh.F.copy()),
                                     chart=np.repeat([0, 1], plane.n_faces), n_charts=2)
        if ok:
            assert_valid_atlas(layout, mesh)
        else:
            with pytest.raises(AssertionError, match="closer than 4 texels"):
                assert_valid_atlas(layout, mesh)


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


# --------------------------------------------------------------------------- packing: masks as runs
# The packer keeps every mask as runs of texels per row (see ``packing._raster``); these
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
    start, lo, hi, w, sx, sy = pk._raster(np.ascontiguousarray(points), edges, pad, cell)
    h = start.size - 1
    assert h % cell == 0 and w % cell == 0
    assert (np.diff(start) >= 0).all() and (lo <= hi).all()
    # Maximal runs: increasing, neither overlapping nor touching within a row.
    inner = np.ones(lo.size, bool)
    inner[start[:-1][start[:-1] < lo.size]] = False
    assert (lo[1:][inner[1:]] > hi[:-1][inner[1:]] + 1).all()
    fresh = _grown_footprint(points + (sx, sy), edges, pad, (h, w))
    np.testing.assert_array_equal(pk._paint(start, lo, hi, w), fresh)


def test_run_raster_equals_the_grown_footprint_of_random_polygons():
    """Random parts of random triangulations (concave outlines, holes, several pieces),
    turned and scaled at random, and one whose vertices lie on a quarter-texel lattice
    (crossings on texel borders and centers): the runs paint exactly footprint + maximum
    filter, for pads 0 to 3 and cells 1, 2, 4."""
    rng = np.random.default_rng(21)
    for seed in range(24):
        uv, tris = _random_chart(100 + seed, n=int(rng.integers(8, 60)))
        keep = rng.permutation(tris.shape[0])[: max(1, int(rng.uniform(0.4, 1.0) * tris.shape[0]))]
        edges = pk.boundary_edges(tris[keep])
        points = uv @ pk._rotation(rng.uniform(0, 2 * np.pi)).T * rng.uniform(3.0, 60.0)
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
            np.testing.assert_array_equal(pk._paint(*runs), mask)
            start, lo, hi, tw = pk._turn_runs(*runs)
            np.testing.assert_array_equal(pk._paint(start, lo, hi, tw), mask.T[:, ::-1])
            np.testing.assert_array_equal(pk._paint(*pk._turn_runs(start, lo, hi, tw)), mask[::-1, ::-1])
            np.testing.assert_array_equal(pk._paint(*pk._half_turn(*runs)), mask[::-1, ::-1])
            for k in range(4):
                np.testing.assert_array_equal(pk._paint(*pk._turned(*runs, k)), np.rot90(mask, k, axes=(1, 0)))
            padded = np.pad(mask, ((h, 2 * h), (0, 0)))
            for first, apart in ((0, 1), (-2, 1), (0, 2), (-3, 4), (1, 3)):
                rows = h + abs(first)
                both = padded[h + first:h + first + rows] | padded[h + first + apart:h + first + apart + rows]
                np.testing.assert_array_equal(pk._paint(*pk._pair_union(*runs[:3], first, apart, rows), w), both)
            blocks = mask.reshape(h // cell, cell, w // cell, cell).any(axis=(1, 3))
            np.testing.assert_array_equal(pk._paint(*pk._cells(*runs, cell)), blocks)
            out_lo, out_hi = np.empty(w + 1, np.int64), np.empty(w + 1, np.int64)
            for r in range(h):
                for q in (r - 1, r + 1, int(rng.integers(0, h))):
                    n = pk._minus(*runs[:3], r, q, out_lo, out_hi, 0)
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
        canvas = pk._Canvas(G, 1)
        canvas.cells[:] = occ
        for r in np.flatnonzero(occ.any(axis=1)):
            pk._index_row(canvas.cells, *canvas.c_index, canvas.c_used, canvas.c_longest, r, 0, G)
        h, w = rng.integers(1, G // 2 + 2, 2)
        mask = rng.random((h, w)) < rng.choice([0.5, 0.9, 1.0, 1.0])
        mask[0, 0] = mask[-1, -1] = True
        start, lo, hi, _ = _runs_of(mask)
        got = pk._lowest(*canvas.c_index, canvas.c_used, canvas.c_longest, start, lo, hi, w,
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
    canvas = pk._Canvas(6, 1)
    canvas.cells[:] = occ
    for r in range(3):
        pk._index_row(canvas.cells, *canvas.c_index, canvas.c_used, canvas.c_longest, r, 0, 6)
    start, lo, hi, w = _runs_of(np.array([[True, True, False], [True, True, True]]))
    assert pk._lowest(*canvas.c_index, canvas.c_used, canvas.c_longest, start, lo, hi, w, 5, 36) == 2 * 6 + 2
