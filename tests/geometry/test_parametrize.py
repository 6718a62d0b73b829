"""Disk unfoldings against analytic truth: isometric cylinders and planes, flip-free
harmonic maps, LSCM on every solve path equal to libigl's."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from data_gen import flat_plane
from data_gen.uv_shapes import cut_cylinder, hemisphere
from meshlab_vis.errors import MeshError
from meshlab_vis.geometry import parametrize as pz
from meshlab_vis.geometry import uv_metrics as um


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
