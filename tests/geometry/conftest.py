"""Meshes shared by the atlas tests: the bunny and a 500-face LOD of it."""

from __future__ import annotations

import pytest

from data_gen import bunny_path
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import as_mesh


@pytest.fixture(scope="module")
def bunny():
    return load_mesh(bunny_path())


@pytest.fixture(scope="module")
def lod(bunny):
    # Every parameter passed (simplify.quadric_collapse): pymeshlab keeps a filter's last
    # values as the next call's defaults within a process, so a bare call would depend on
    # which tests ran before it in the same worker.
    from meshlab_vis.geometry.simplify import quadric_collapse

    V, F = quadric_collapse(bunny.V, bunny.F, 500)
    return as_mesh(V, F)
