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


def write_glb_asset(mesh: Mesh, path: str | os.PathLike) -> Path:
    """``mesh`` (one textured material, per-corner UVs) as a glTF binary asset written by
    trimesh: vertices split where UVs are (as glTF stores them), the texture as its
    ``baseColorTexture``."""
    import trimesh
    from PIL import Image

    corners = mesh.F.ravel()
    V = mesh.V[corners]
    uv = mesh.UV[mesh.FUV.ravel()]
    key = np.column_stack([corners, mesh.FUV.ravel()])
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    material = trimesh.visual.material.PBRMaterial(
        baseColorTexture=Image.fromarray(mesh.materials[0].texture), metallicFactor=0.0, roughnessFactor=0.7)
    tm = trimesh.Trimesh(V[first], inverse.reshape(-1, 3), process=False,
                         visual=trimesh.visual.TextureVisuals(uv=uv[first], material=material))
    path = Path(path)
    path.write_bytes(trimesh.exchange.gltf.export_glb(tm))
    return path


def load_glb_asset(path: str | os.PathLike) -> Mesh:
    """The first textured primitive of a GLB file read by trimesh, as a Mesh."""
    import trimesh

    tm = trimesh.load(str(path), force="mesh", process=False)
    material = tm.visual.material
    texture = np.asarray(material.baseColorTexture.convert("RGBA"))
    factor = np.asarray(material.baseColorFactor if material.baseColorFactor is not None else [255] * 4) / 255.0
    F = np.asarray(tm.faces)
    return as_mesh(np.asarray(tm.vertices), F, UV=np.asarray(tm.visual.uv), FUV=F,
                   materials=(as_material("asset", base_color=factor, texture=texture, texture_source=str(path)),))
