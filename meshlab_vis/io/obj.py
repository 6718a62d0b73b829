"""Wavefront OBJ + MTL: an LOD with per-corner UVs and normals, and its normal map.

``save_obj`` writes the OBJ alone (the caller stages it, as the reports do);
``write_obj_bundle`` writes ``NAME.obj``, ``NAME.mtl`` and ``NAME_normal.png`` side by side,
each atomically.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import MATERIALS
from meshlab_vis.errors import OutputError
from meshlab_vis.io.images import save_map
from meshlab_vis.mesh import Mesh


def save_obj(mesh: Mesh, path: str | os.PathLike, *, mtllib: str | None = None, material: str | None = None) -> None:
    """Write a Wavefront OBJ with positions, vertex normals and per-corner UVs.

    Faces are written as ``f v/vt/vn`` (1-based) so UV seams survive. ``mtllib`` and
    ``material`` reference a companion ``.mtl``. The caller is responsible for atomicity
    (``report`` writes into a staging directory).
    """
    with open(path, "w", encoding="ascii") as fh:
        fh.write("# written by meshlab_vis\n")
        if mtllib:
            fh.write(f"mtllib {mtllib}\n")
        np.savetxt(fh, mesh.V, fmt="v %.8g %.8g %.8g")
        if mesh.has_uv:
            np.savetxt(fh, mesh.UV, fmt="vt %.8g %.8g")
        if mesh.N is not None:
            np.savetxt(fh, mesh.N, fmt="vn %.6g %.6g %.6g")
        if material:
            fh.write(f"usemtl {material}\n")
        F = mesh.F + 1
        if mesh.has_uv and mesh.N is not None:
            idx = np.stack([F, mesh.FUV + 1, F], axis=2).reshape(-1, 9)
            np.savetxt(fh, idx, fmt="f %d/%d/%d %d/%d/%d %d/%d/%d")
        elif mesh.has_uv:
            idx = np.stack([F, mesh.FUV + 1], axis=2).reshape(-1, 6)
            np.savetxt(fh, idx, fmt="f %d/%d %d/%d %d/%d")
        elif mesh.N is not None:
            idx = np.stack([F, F], axis=2).reshape(-1, 6)
            np.savetxt(fh, idx, fmt="f %d//%d %d//%d %d//%d")
        else:
            np.savetxt(fh, F, fmt="f %d %d %d")


def mtl_text(name: str, normal_map: str, color, basecolor_map: str | None = None) -> str:
    """The MTL of an LOD: diffuse ``color`` (r, g, b in [0, 1]; white under a base-colour
    map), the base-colour map file ``basecolor_map`` (``map_Kd``, sRGB) if any, and the
    tangent-space normal map file ``normal_map`` (``norm`` for three.js, ``map_Bump`` for
    Blender)."""
    r, g, b = (1.0, 1.0, 1.0) if basecolor_map else color
    diffuse_map = f"map_Kd {basecolor_map}\n" if basecolor_map else ""
    return (
        "# written by meshlab_vis\n"
        f"newmtl {name}\n"
        "Ka 0.2 0.2 0.2\n"
        f"Kd {r:.4f} {g:.4f} {b:.4f}\n"
        f"{diffuse_map}"
        "Ks 0.25 0.25 0.25\n"
        "Ns 24\n"
        "illum 2\n"
        "# tangent-space normal map, OpenGL (+Y) convention, linear colour\n"
        f"norm {normal_map}\n"
        f"map_Bump -bm 1.0 {normal_map}\n"
    )


def write_obj_bundle(path: str | os.PathLike, mesh: Mesh, normal_rgb: np.ndarray, *, color=None) -> list[Path]:
    """Write the OBJ, its MTL and the normal map next to it; returns the three paths.

    Each file goes to a temporary name first and is renamed into place, so a failed export
    leaves no half-written file.

    Parameters
    ----------
    path : path ending in ``.obj``
    mesh : Mesh
        The LOD (UVs per corner, normals).
    normal_rgb : (h, w, 3) float in [0, 1] or uint8
        Tangent-space normal map indexed ``[y, x]`` with y growing with v.
    """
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
        tmp_mtl.write_text(mtl_text(stem, png.name, color or MATERIALS.surface_color), encoding="ascii")
        os.replace(tmp_mtl, mtl)
        os.replace(tmp_obj, path)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        for tmp in (tmp_obj, tmp_mtl):
            if tmp.exists():
                tmp.unlink()
    return [path, mtl, png]
