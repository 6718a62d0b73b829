"""Simplification: the face target, a closed manifold result that stays on the surface."""

import numpy as np
import pytest

from data_gen import displaced_sphere, flat_plane
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.mesh import edge_topology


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


def test_staged_prepass_on_both_halves_stays_close():
    from meshlab_vis.geometry.simplify import prepass

    sphere, _ = displaced_sphere(subdivisions=6, amplitude=0.0)  # 81,920 faces
    V, F = prepass(sphere.V, sphere.F, 8_000)
    assert 7_000 <= F.shape[0] <= 8_000
    topo = edge_topology(F)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0
    assert np.abs(np.linalg.norm(V, axis=1) - 1.0).max() < 1e-6  # original vertices kept


def test_fitting_moves_vertices_closer():
    from meshlab_vis.geometry.lod_fit import SurfaceReference, fit_vertices
    from meshlab_vis.geometry.simplify import fast_quadric

    sphere, _ = displaced_sphere(subdivisions=5, amplitude=0.0)
    V, F = fast_quadric(sphere.V, sphere.F, 200)
    reference = SurfaceReference(sphere.V, sphere.V, sphere.F)
    before = reference.estimate(V, F)
    fitted, after = fit_vertices(V, F, reference)
    assert after.mean < 0.8 * before.mean and after.max <= before.max * 1.05
    # Against the analytic surface: the fitted vertices stay near the unit sphere (they
    # move outward, so the flat faces straddle it instead of cutting inside).
    r = np.linalg.norm(fitted, axis=1)
    assert np.abs(r - 1.0).max() < 0.05 and np.median(r) > 1.0
