"""The project's mesh archive: ``.npz`` with ``V``, ``F`` and the optional ``N``, ``UV``,
``FUV``, per-corner ``tangents`` and the appearance: ``colors``, ``face_material`` and the
materials as ``material_names`` (k,) str, ``material_colors`` (k, 4) and one
``material_texture_<i>`` (h, w, 4) uint8 per textured material (uncompressed: it loads in
well under a second)."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np

from meshlab_vis.errors import MeshError
from meshlab_vis.mesh import Mesh, as_material, as_mesh

ARRAYS = ("V", "F", "N", "UV", "FUV", "tangents", "colors", "face_material")
INTEGER_ARRAYS = ("F", "FUV", "face_material")


def load_npz(path: Path) -> Mesh:
    """Read and validate a mesh ``.npz``; :class:`MeshError` if it is not one."""
    return as_mesh(**read_npz(path))


def _members(source) -> dict[str, np.ndarray]:
    """Every ``.npy`` member of the archive, each checked against its stored size before
    its array is allocated (a header may declare any shape)."""
    from numpy.lib import format as npy

    arrays = {}
    with zipfile.ZipFile(source) as archive:
        for info in archive.infolist():
            name = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
            with archive.open(info) as member:
                version = npy.read_magic(member)
                if version not in ((1, 0), (2, 0)):
                    raise MeshError(f"member {info.filename!r} is not a .npy array of format 1.0 or 2.0")
                read_header = npy.read_array_header_1_0 if version == (1, 0) else npy.read_array_header_2_0
                shape, fortran, dtype = read_header(member)
                if dtype.hasobject:
                    raise MeshError(f"member {info.filename!r} holds Python objects, which are not read")
                need = int(np.prod(shape, dtype=object)) * dtype.itemsize
                if need > info.file_size:
                    raise MeshError(f"member {info.filename!r} declares {need:,} bytes of data but holds "
                                    f"{info.file_size:,}; the archive is corrupt")
            with archive.open(info) as member:
                arrays[name] = npy.read_array(member, allow_pickle=False)
    return arrays


def read_npz(source) -> dict:
    """The arrays of :func:`~meshlab_vis.mesh.as_mesh` from a mesh ``.npz`` (a path or a
    binary file object)."""
    try:
        arrays = _members(source)
    except MeshError:
        raise
    except Exception as exc:  # zipfile / format / value / EOF errors from a corrupt archive
        raise MeshError(f"not a readable .npz mesh ({type(exc).__name__}: {str(exc)[:200]})") from None
    if "V" not in arrays or "F" not in arrays:
        raise MeshError(f"a mesh .npz needs arrays 'V' and 'F', found {sorted(arrays)}")
    out = {k: arrays[k] for k in ARRAYS if k in arrays}
    for name, array in out.items():
        kinds = "iu" if name in INTEGER_ARRAYS else "iuf"
        if array.dtype.kind not in kinds:
            raise MeshError(f"array '{name}' has type {array.dtype}; it must hold "
                            + ("integers" if name in INTEGER_ARRAYS else "real numbers"))
    if "material_names" in arrays:
        names = arrays["material_names"]
        colors = arrays.get("material_colors")
        if names.ndim != 1 or names.dtype.kind != "U" or colors is None or colors.shape != (names.size, 4):
            raise MeshError("the .npz materials need material_names (k,) and material_colors (k, 4)")
        for i in range(names.size):
            texture = arrays.get(f"material_texture_{i}")
            if texture is not None and texture.dtype.kind not in "uif":
                raise MeshError(f"material_texture_{i} has type {texture.dtype}; it must hold numbers")
        out["materials"] = [
            as_material(str(name), colors[i], texture=arrays.get(f"material_texture_{i}"),
                        texture_source=f"{name} (from the .npz)" if f"material_texture_{i}" in arrays else None)
            for i, name in enumerate(names)
        ]
    return out


def save_npz(mesh: Mesh, path: str | os.PathLike) -> None:
    """Write the mesh, its attributes and appearance to ``path`` (``.npz``, uncompressed)."""
    arrays = {k: getattr(mesh, k) for k in ARRAYS}
    arrays = {k: v for k, v in arrays.items() if v is not None}
    if mesh.materials:
        arrays["material_names"] = np.array([m.name for m in mesh.materials], dtype=np.str_)
        arrays["material_colors"] = np.stack([m.base_color for m in mesh.materials])
        for i, mat in enumerate(mesh.materials):
            if mat.texture is not None:
                arrays[f"material_texture_{i}"] = mat.texture
    np.savez(path, **arrays)
