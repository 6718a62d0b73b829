"""Meshes shared by the atlas tests: the bunny and a 500-face LOD of it."""

from __future__ import annotations

import numpy as np
import pytest

from data_gen import bunny_path
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import as_mesh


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
