"""Hausdorff distance against an exact answer."""

import numpy as np
import pytest

from data_gen import displaced_sphere
from meshlab_vis.geometry.distance import hausdorff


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


def test_a_vertex_tree_started_early_gives_the_same_distance():
    from data_gen import displaced_sphere
    from meshlab_vis.geometry.distance import VertexTree, hausdorff, needs_vertex_tree
    from meshlab_vis.geometry.simplify import simplify

    high = displaced_sphere(subdivisions=8, amplitude=0.02)[0]  # 1.3M faces: the k-d tree's side
    assert needs_vertex_tree(high)
    tree = VertexTree(high.V)
    low = simplify(high, faces=300).mesh
    assert hausdorff(high, low, tree=tree) == hausdorff(high, low)
