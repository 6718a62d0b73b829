"""Geometry stages against exact answers."""

import numpy as np
import pytest

from data_gen import displaced_sphere, flat_plane
from meshlab_vis.errors import MeshError, OptionError
from meshlab_vis.geometry.distance import hausdorff
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.geometry.tangents import compute_tangents, fragment_frame
from meshlab_vis.mesh import as_mesh, edge_topology, face_areas


def test_vertex_normals_of_sphere_are_radial():
    sphere, _ = displaced_sphere(subdivisions=3, amplitude=0.0)
    n = vertex_normals(sphere.V, sphere.F)
    radial = sphere.V / np.linalg.norm(sphere.V, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip((n * radial).sum(1), -1, 1))).max() < 1.0


@pytest.mark.parametrize("staged", [False, True])
def test_simplify_hits_target_and_stays_close(staged):
    sphere, _ = displaced_sphere(subdivisions=5, amplitude=0.0)  # 20,480 faces
    result = simplify(sphere, faces=500, staged=staged)
    low = result.mesh
    assert abs(low.n_faces - 500) <= 4
    topo = edge_topology(low.F)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0
    # Every LOD vertex stays near the unit sphere.
    assert np.abs(np.linalg.norm(low.V, axis=1) - 1.0).max() < 0.02
    assert np.allclose(np.linalg.norm(low.N, axis=1), 1.0)


def test_simplify_rejects_bad_targets():
    plane = flat_plane(4)
    with pytest.raises(OptionError, match="only 32 faces"):
        simplify(plane, faces=40)
    with pytest.raises(OptionError, match="at least 4"):
        simplify(plane, faces=2)


def test_hausdorff_of_sphere_and_inscribed_polyhedron():
    fine, _ = displaced_sphere(subdivisions=5, amplitude=0.0)
    coarse, _ = displaced_sphere(subdivisions=1, amplitude=0.0)
    d = hausdorff(fine, coarse, samples=20000, low_samples=20000)
    # The coarse icosphere's faces are inside the unit sphere: the largest gap is at a
    # face centre, 1 - |centroid| (vertices are on the sphere).
    centroid = np.linalg.norm(coarse.V[coarse.F].mean(axis=1), axis=1)
    gap = 1.0 - centroid.min()
    assert d.max == pytest.approx(gap, rel=0.08)
    assert d.mean < d.max


def test_tangents_of_plane_follow_uv_axes():
    plane = compute_tangents(flat_plane(3))
    t = plane.tangents.reshape(-1, 4)
    np.testing.assert_allclose(t[:, :3], np.tile([1.0, 0.0, 0.0], (len(t), 1)), atol=1e-12)
    np.testing.assert_array_equal(t[:, 3], 1.0)


def test_mirrored_uvs_flip_handedness_and_rotated_uvs_rotate_tangent():
    plane = flat_plane(2)
    mirrored = compute_tangents(plane.replace(UV=plane.UV * [-1.0, 1.0] + [1.0, 0.0]))
    t = mirrored.tangents.reshape(-1, 4)
    np.testing.assert_allclose(t[:, :3], np.tile([-1.0, 0.0, 0.0], (len(t), 1)), atol=1e-12)
    np.testing.assert_array_equal(t[:, 3], -1.0)
    # bitangent = w cross(N, T) = -1 * (z x -x) = +y: v still runs along +y.
    T, B, N = fragment_frame(mirrored.N[mirrored.F].reshape(-1, 3), t)
    np.testing.assert_allclose(B, np.tile([0.0, 1.0, 0.0], (len(B), 1)), atol=1e-12)
    # (u, v) -> (v, 1 - u): u now runs along +y, a rotation (w stays +1).
    rotated = compute_tangents(plane.replace(UV=plane.UV[:, ::-1].copy() * [1.0, -1.0] + [0.0, 1.0]))
    np.testing.assert_allclose(rotated.tangents.reshape(-1, 4)[:, :3], np.tile([0.0, 1.0, 0.0], (len(t), 1)), atol=1e-12)
    np.testing.assert_array_equal(rotated.tangents[..., 3], 1.0)  # a rotation keeps w


def test_tangents_are_unit_and_orthogonal_on_curved_mesh():
    sphere, _ = displaced_sphere(subdivisions=3, amplitude=0.05)
    # A UV per corner from a spherical projection (per-face, so seams are everywhere).
    P = sphere.V[sphere.F].reshape(-1, 3)
    uv = np.column_stack([np.arctan2(P[:, 0], P[:, 2]) / (2 * np.pi) + 0.5, P[:, 1] * 0.5 + 0.5])
    mesh = compute_tangents(sphere.replace(UV=uv, FUV=np.arange(len(uv)).reshape(-1, 3)))
    t = mesh.tangents.reshape(-1, 4)
    n = mesh.N[mesh.F].reshape(-1, 3)
    np.testing.assert_allclose(np.linalg.norm(t[:, :3], axis=1), 1.0, atol=1e-9)
    assert np.abs((t[:, :3] * n).sum(1)).max() < 1e-9
    assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}


def test_tangents_need_uvs():
    sphere, _ = displaced_sphere(subdivisions=1)
    with pytest.raises(MeshError, match="texture coordinates"):
        compute_tangents(sphere)


def test_face_areas():
    mesh = as_mesh([[0, 0, 0], [2, 0, 0], [0, 3, 0]], [[0, 1, 2]])
    assert face_areas(mesh.V, mesh.F)[0] == pytest.approx(3.0)
