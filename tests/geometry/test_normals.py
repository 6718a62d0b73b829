"""Vertex normals against exact answers."""

import numpy as np

from data_gen import displaced_sphere
from meshlab_vis.geometry.normals import vertex_normals


def test_vertex_normals_of_sphere_are_radial():
    sphere, _ = displaced_sphere(subdivisions=3, amplitude=0.0)
    n = vertex_normals(sphere.V, sphere.F)
    radial = sphere.V / np.linalg.norm(sphere.V, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip((n * radial).sum(1), -1, 1))).max() < 1.0
