"""Meshes to PyVista polydata and back: arrays, dtypes, seams and round trips."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from data_gen import flat_plane
from meshlab_vis.errors import MeshError
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.mesh import as_mesh
from meshlab_vis.render.polydata import TANGENT_ARRAY, from_pyvista, to_pyvista


@pytest.fixture(scope="module")
def seamed():
    """A unit square of two triangles whose shared corners have different UVs in each
    face (a seam along the diagonal), with normals and tangents."""
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3]])
    UV = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.6, 0.0], [1.0, 0.5], [0.6, 0.5]])
    FUV = np.array([[0, 1, 2], [3, 4, 5]])
    N = np.tile([0.0, 0.0, 1.0], (4, 1))
    return compute_tangents(as_mesh(V, F, N=N, UV=UV, FUV=FUV))


def test_indexed_mesh_keeps_its_vertices(seamed):
    mesh = as_mesh(seamed.V, seamed.F, N=seamed.N)  # no per-corner attributes
    poly = to_pyvista(mesh)
    assert isinstance(poly, pv.PolyData)
    assert poly.points.dtype == np.float64
    np.testing.assert_array_equal(poly.points, mesh.V)
    np.testing.assert_array_equal(poly.regular_faces, mesh.F)
    normals = poly.point_data.active_normals
    assert normals.dtype == np.float32
    np.testing.assert_array_equal(normals, mesh.N)
    assert poly.point_data.active_texture_coordinates is None
    assert TANGENT_ARRAY not in poly.point_data


def test_per_corner_attributes_split_every_corner(seamed):
    poly = to_pyvista(seamed)
    m = seamed.n_faces
    assert poly.n_points == 3 * m
    np.testing.assert_array_equal(poly.regular_faces, np.arange(3 * m).reshape(m, 3))
    np.testing.assert_array_equal(poly.points, seamed.V[seamed.F].reshape(-1, 3))
    uv = poly.point_data.active_texture_coordinates
    assert uv.dtype == np.float32
    # The seam's corners keep each face's own UV: vertex 0 is (0, 0) in face 0, (0.6, 0) in face 1.
    np.testing.assert_allclose(uv[[0, 3]], [[0.0, 0.0], [0.6, 0.0]])
    np.testing.assert_allclose(uv, seamed.UV[seamed.FUV].reshape(-1, 2), atol=1e-7)
    tangents = poly.point_data[TANGENT_ARRAY]
    assert tangents.dtype == np.float32 and tangents.shape == (3 * m, 4)
    np.testing.assert_allclose(tangents, seamed.tangents.reshape(-1, 4), atol=1e-7)
    np.testing.assert_array_equal(poly.point_data.active_normals, np.tile([0.0, 0.0, 1.0], (3 * m, 1)))


def test_without_attributes_only_positions_and_triangles(seamed):
    poly = to_pyvista(seamed, attributes=False)
    np.testing.assert_array_equal(poly.points, seamed.V)
    np.testing.assert_array_equal(poly.regular_faces, seamed.F)
    assert poly.point_data.keys() == []


def test_polydata_owns_its_points(seamed):
    poly = to_pyvista(seamed, attributes=False)
    poly.points[0] = (5.0, 5.0, 5.0)
    assert seamed.V[0].tolist() == [0.0, 0.0, 0.0]


def test_round_trip_of_an_indexed_mesh():
    mesh = flat_plane(3)
    mesh = as_mesh(mesh.V, mesh.F, N=mesh.N)
    back = from_pyvista(to_pyvista(mesh))
    np.testing.assert_array_equal(back.V, mesh.V)
    np.testing.assert_array_equal(back.F, mesh.F)
    np.testing.assert_allclose(back.N, mesh.N, atol=1e-7)
    assert not back.has_uv and back.tangents is None


def test_round_trip_keeps_every_corner(seamed):
    back = from_pyvista(to_pyvista(seamed))
    assert back.n_faces == seamed.n_faces
    np.testing.assert_array_equal(back.V[back.F], seamed.V[seamed.F])
    np.testing.assert_allclose(back.UV[back.FUV], seamed.UV[seamed.FUV], atol=1e-7)
    np.testing.assert_allclose(back.N[back.F], seamed.N[seamed.F], atol=1e-7)
    np.testing.assert_allclose(back.tangents, seamed.tangents, atol=1e-7)
    # ...and a second trip changes nothing.
    again = from_pyvista(to_pyvista(back))
    np.testing.assert_array_equal(again.V, back.V)
    np.testing.assert_array_equal(again.tangents, back.tangents)


def test_from_pyvista_triangulates_and_reads_normals_and_uvs():
    plane = pv.Plane(i_resolution=3, j_resolution=2)  # 6 quads, normals and TCoords
    mesh = from_pyvista(plane)
    assert mesh.n_faces == 12 and mesh.n_vertices == plane.n_points
    np.testing.assert_allclose(mesh.N, np.tile([0.0, 0.0, 1.0], (mesh.n_vertices, 1)), atol=1e-7)
    np.testing.assert_allclose(mesh.UV, plane.active_texture_coordinates)
    np.testing.assert_array_equal(mesh.FUV, mesh.F)
    # Triangulating keeps the area: the plane is 1 x 1.
    e1 = mesh.V[mesh.F[:, 1]] - mesh.V[mesh.F[:, 0]]
    e2 = mesh.V[mesh.F[:, 2]] - mesh.V[mesh.F[:, 0]]
    assert 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1).sum() == pytest.approx(1.0)


def test_from_pyvista_leaves_out_tangents_without_handedness():
    plane = pv.Plane(i_resolution=1, j_resolution=1).triangulate()
    plane.point_data[TANGENT_ARRAY] = np.tile([1.0, 0.0, 0.0], (plane.n_points, 1))
    assert from_pyvista(plane).tangents is None


def test_from_pyvista_refuses_what_is_not_a_surface():
    with pytest.raises(MeshError, match="no polygons"):
        from_pyvista(pv.PolyData(np.random.default_rng(0).random((10, 3))))
    with pytest.raises(MeshError, match="PolyData"):
        from_pyvista(pv.ImageData(dimensions=(2, 2, 2)))
