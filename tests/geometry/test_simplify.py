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
