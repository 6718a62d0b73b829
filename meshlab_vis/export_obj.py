"""Wavefront export of an LOD with its normal map: ``NAME.obj``, ``NAME.mtl`` and
``NAME_normal.png`` side by side, the files the demo report writes for its LOD."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from meshlab_vis.errors import OutputError
from meshlab_vis.mesh import Mesh


def write_obj_bundle(path: str | os.PathLike, mesh: Mesh, normal_rgb: np.ndarray, *, color=None) -> list[Path]:
    """Write the OBJ, its MTL and the normal map next to it; returns the three paths.

    Each file goes to a temporary name first and is renamed into place, so a failed export
    leaves no half-written file.

    Parameters
    ----------
    path : path ending in ``.obj``
    mesh : Mesh
        The LOD (UVs per corner, normals).
    normal_rgb : (h, w, 3) float in [0, 1]
        Tangent-space normal map indexed ``[y, x]`` with y growing with v.
    """
    from meshlab_vis.bake.images import save_map
    from meshlab_vis.mesh import save_obj
    from meshlab_vis.render.materials import Surface
    from meshlab_vis.report import _mtl

    path = Path(path)
    if path.suffix.lower() != ".obj":
        raise OutputError(f"{path}: the Wavefront export needs a .obj file name")
    stem = path.stem
    mtl, png = path.with_name(f"{stem}.mtl"), path.with_name(f"{stem}_normal.png")
    tmp_obj = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp_mtl = mtl.with_name(f".{mtl.name}.tmp-{os.getpid()}")
    try:
        save_map(png, normal_rgb)
        save_obj(mesh, tmp_obj, mtllib=mtl.name, material=stem)
        tmp_mtl.write_text(_mtl(stem, png.name, color or Surface().color), encoding="ascii")
        os.replace(tmp_mtl, mtl)
        os.replace(tmp_obj, path)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        for tmp in (tmp_obj, tmp_mtl):
            if tmp.exists():
                tmp.unlink()
    return [path, mtl, png]
