"""pymeshlab's own coloured sample meshes as :class:`~meshlab_vis.mesh.Mesh` objects, read
through pymeshlab (for the colour benchmark: its files are the peers' inputs too)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from meshlab_vis.mesh import Mesh, as_material, as_mesh


def sample_dir() -> Path:
    """pymeshlab's ``tests/sample_meshes`` folder."""
    import pymeshlab

    return Path(os.path.dirname(pymeshlab.__file__)) / "tests" / "sample_meshes"


def load_coloured(path: str | os.PathLike) -> Mesh:
    """A mesh with its vertex colours, or with its per-wedge UVs and first texture, as
    pymeshlab reads it."""
    import imageio.v3 as iio
    import pymeshlab

    path = Path(path)
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    m = ms.current_mesh()
    V, F = m.vertex_matrix(), m.face_matrix()
    if m.has_wedge_tex_coord() and m.texture_number() > 0:
        uv = m.wedge_tex_coord_matrix().reshape(-1, 2)
        name = next(iter(m.textures()))
        material = as_material("texture", texture=iio.imread(path.parent / name), texture_source=name)
        return as_mesh(V, F, UV=uv, FUV=np.arange(3 * len(F)).reshape(-1, 3), materials=(material,))
    if m.has_vertex_color():
        return as_mesh(V, F, colors=m.vertex_color_matrix())
    raise ValueError(f"{path} has neither a texture nor vertex colours")
