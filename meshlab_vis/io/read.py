"""Reading mesh files: OBJ, PLY, STL, OFF and the project's ``.npz``.

Files are read with trimesh (pure Python/numpy readers: a malformed file raises an
exception instead of crashing the process, as some native readers do) after a sniff of
the file itself; every array is then validated by :func:`~meshlab_vis.mesh.as_mesh`
before any native library sees it.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import MAX_FILE_BYTES
from meshlab_vis.errors import MeshError
from meshlab_vis.io.npz import load_npz
from meshlab_vis.mesh import Mesh, as_mesh

SUPPORTED_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".npz")


def _sniff(path: Path) -> str:
    """Check the file exists, is not empty or huge, and has a known format; return suffix."""
    if not path.exists():
        raise MeshError(f"{path}: no such file")
    if path.is_dir():
        raise MeshError(f"{path}: is a directory, not a mesh file")
    suffix = path.suffix.lower()
    if suffix not in SUPPORTED_SUFFIXES:
        raise MeshError(
            f"{path}: unsupported format '{suffix or '(none)'}'; use one of "
            + ", ".join(s.lstrip(".").upper() for s in SUPPORTED_SUFFIXES)
        )
    size = path.stat().st_size
    if size == 0:
        raise MeshError(f"{path}: the file is empty")
    if size > MAX_FILE_BYTES:
        raise MeshError(f"{path}: {size / 1024**3:.1f} GiB is larger than the supported 4 GiB")
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError as exc:
        raise MeshError(f"{path}: cannot be read ({exc.strerror})") from None
    if suffix == ".ply" and not head.startswith(b"ply"):
        raise MeshError(f"{path}: not a PLY file (it does not start with 'ply')")
    if suffix == ".off" and not head.lstrip().upper().startswith((b"OFF", b"NOFF", b"COFF", b"CNOFF")):
        raise MeshError(f"{path}: not an OFF file (it does not start with 'OFF')")
    if suffix == ".stl" and not head.lstrip().startswith(b"solid"):
        # Binary STL: the size must match the triangle count exactly.
        if size < 84:
            raise MeshError(f"{path}: truncated binary STL ({size} bytes, the header alone is 84)")
        count = int(np.frombuffer(head[80:84], dtype="<u4")[0])
        if size != 84 + 50 * count:
            raise MeshError(
                f"{path}: binary STL declares {count:,} triangles ({84 + 50 * count:,} bytes) "
                f"but the file has {size:,} bytes; it is truncated or not an STL file"
            )
    if suffix in (".obj", ".off") and b"\x00" in head:
        raise MeshError(f"{path}: binary data in a text {suffix[1:].upper()} file")
    return suffix


def load_mesh(path: str | os.PathLike) -> Mesh:
    """Read an OBJ, PLY, STL, OFF or mesh ``.npz`` file and validate it.

    Polygons are triangulated (fan). Raises :class:`MeshError` with the reason for any
    unreadable, empty, non-triangle, non-finite or out-of-range input.
    """
    path = Path(path)
    suffix = _sniff(path)
    if suffix == ".npz":
        return load_npz(path)
    import trimesh  # deferred: import cost only when a file is read

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load(str(path), file_type=suffix[1:], process=False, force="mesh")
    except MeshError:
        raise
    except Exception as exc:  # trimesh raises many exception types for malformed input
        raise MeshError(f"{path}: cannot parse as {suffix[1:].upper()} ({type(exc).__name__}: {exc})") from None
    faces = getattr(loaded, "faces", None)
    verts = getattr(loaded, "vertices", None)
    if faces is None or verts is None or len(faces) == 0:
        raise MeshError(f"{path}: contains no triangles (a point cloud or lines only?); a triangle mesh is needed")
    V, F = np.asarray(verts), np.asarray(faces)
    uv = getattr(getattr(loaded, "visual", None), "uv", None)
    try:
        if uv is not None and len(uv) == len(V) and np.isfinite(np.asarray(uv, float)).all():
            # trimesh splits vertices along UV seams; weld positions back so shading
            # normals stay smooth across seams, and keep the UVs per corner.
            welded, remap = np.unique(np.asarray(V, np.float64), axis=0, return_inverse=True)
            F_int = np.asarray(F, np.int64)
            return as_mesh(welded, remap.ravel()[F_int], UV=np.asarray(uv, np.float64), FUV=F_int)
        return as_mesh(V, F)
    except MeshError as exc:
        raise MeshError(f"{path}: {exc}") from None
