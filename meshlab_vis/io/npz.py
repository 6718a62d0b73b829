"""The project's mesh archive: ``.npz`` with ``V``, ``F`` and the optional ``N``, ``UV``,
``FUV`` and per-corner ``tangents`` arrays (uncompressed: it loads in well under a second)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from meshlab_vis.errors import MeshError
from meshlab_vis.mesh import Mesh, as_mesh


def load_npz(path: Path) -> Mesh:
    """Read and validate a mesh ``.npz``; :class:`MeshError` if it is not one."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except Exception as exc:  # zipfile / pickle / value errors from a corrupt archive
        raise MeshError(f"{path}: not a readable .npz mesh ({exc})") from None
    if "V" not in arrays or "F" not in arrays:
        raise MeshError(f"{path}: a mesh .npz needs arrays 'V' and 'F', found {sorted(arrays)}")
    return as_mesh(**{k: arrays.get(k) for k in ("V", "F", "N", "UV", "FUV", "tangents")})


def save_npz(mesh: Mesh, path: str | os.PathLike) -> None:
    """Write the mesh and its attributes to ``path`` (``.npz``, uncompressed for speed)."""
    arrays = {k: getattr(mesh, k) for k in ("V", "F", "N", "UV", "FUV", "tangents")}
    np.savez(path, **{k: v for k, v in arrays.items() if v is not None})
