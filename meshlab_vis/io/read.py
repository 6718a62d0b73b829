"""Reading mesh files: OBJ (+ MTL), PLY, STL, OFF, glTF / GLB and the project's ``.npz``.

:func:`load_mesh` is the entry point. Each format has its own module (:mod:`.obj_read`,
:mod:`.mtl`, :mod:`.ply`, :mod:`.stl`, :mod:`.off`, :mod:`.gltf_read`, :mod:`.npz`) that
turns the file's bytes into arrays; here they are validated by
:func:`~meshlab_vis.mesh.as_mesh`, coordinates are checked against
``defaults.MAX_COORDINATE`` and soups are welded (:mod:`.weld`), before any native
library sees them. Every refusal is a :class:`~meshlab_vis.errors.MeshError` that names
the file; what a reader leaves out (a missing texture) is a
:class:`~meshlab_vis.errors.MeshWarning`.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import MAX_COORDINATE, MAX_FILE_BYTES
from meshlab_vis.errors import MeshError
from meshlab_vis.io.gltf_read import read_gltf
from meshlab_vis.io.npz import read_npz
from meshlab_vis.io.obj_read import read_obj
from meshlab_vis.io.off import read_off
from meshlab_vis.io.ply import read_ply
from meshlab_vis.io.stl import read_stl
from meshlab_vis.io.weld import Weld, weld_mesh
from meshlab_vis.mesh import Mesh, as_mesh

SUPPORTED_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".gltf", ".glb", ".npz")
#: The formats welded by position unless ``weld=False``: STL is a triangle soup, glTF
#: splits a vertex at every UV or normal seam (the UVs stay per corner, so seams stay).
WELD_BY_DEFAULT = (".stl", ".gltf", ".glb")
#: "OBJ, PLY, STL, OFF, glTF, GLB or .npz": how help texts name the formats.
FORMATS_TEXT = "OBJ, PLY, STL, OFF, glTF, GLB or .npz"


def _sniff(path: Path) -> str:
    """Check the file exists, is not empty or huge, and has a known suffix; return it."""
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
        raise MeshError(f"{path}: {size / 1024**3:.1f} GiB is larger than the supported "
                        f"{MAX_FILE_BYTES / 1024**3:.0f} GiB")
    return suffix


def _arrays(data: bytes, suffix: str, base_dir: Path | None, path: Path | None) -> dict:
    if suffix == ".obj":
        return read_obj(data, base_dir)
    if suffix == ".ply":
        return read_ply(data, base_dir, path)
    if suffix == ".stl":
        return read_stl(data)
    if suffix == ".off":
        return read_off(data)
    if suffix in (".gltf", ".glb"):
        return read_gltf(data, base_dir, binary_container=suffix == ".glb")
    if suffix == ".npz":
        return read_npz(io.BytesIO(data))
    raise MeshError(f"unsupported format '{suffix}'")


def check_coordinates(V: np.ndarray) -> None:
    """Refuse coordinates beyond ``MAX_COORDINATE`` (finite values; ``as_mesh`` refuses
    NaN and infinity)."""
    big = np.abs(V) > MAX_COORDINATE
    if big.any():
        row = int(np.nonzero(big.any(axis=1))[0][0])
        raise MeshError(
            f"vertex {row} has a coordinate of magnitude {float(np.abs(V[row]).max()):.3g}, beyond the supported "
            f"{MAX_COORDINATE:.0e} (products of such coordinates overflow); rescale the model")


def parse_mesh(data: bytes, suffix: str, *, base_dir: Path | None = None, path: Path | None = None,
               weld: bool | None = None) -> tuple[Mesh, Weld | None]:
    """A mesh from a file's bytes (``suffix`` says the format).

    ``base_dir`` is where the files it names (MTL, textures, glTF buffers) are looked for
    (None: none are read); ``path``, when the bytes are that file, lets readers map it.
    ``weld``: merge vertices of equal position (None: for the formats of
    ``WELD_BY_DEFAULT``). Returns the mesh and what the weld did (None: no weld).
    """
    suffix = suffix.lower()
    # Readers and the validation do arithmetic on values not yet checked (a glTF node
    # transform, colour scaling, the whole-number test of float indices); whatever
    # overflows or is not finite is refused by the checks, so numpy need not warn.
    with np.errstate(all="ignore"):
        arrays = _arrays(data, suffix, base_dir, path)
        mesh = as_mesh(**arrays)
    check_coordinates(mesh.V)
    if weld is None:
        weld = suffix in WELD_BY_DEFAULT
    if not weld:
        return mesh, None
    return weld_mesh(mesh)


def read_mesh(path: str | os.PathLike, weld: bool | None = None) -> tuple[Mesh, Weld | None]:
    """:func:`load_mesh` and what its weld did (None when there was none)."""
    path = Path(path)
    suffix = _sniff(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MeshError(f"{path}: cannot be read ({exc.strerror})") from None
    try:
        return parse_mesh(data, suffix, base_dir=path.parent, path=path, weld=weld)
    except MeshError as exc:
        raise MeshError(f"{path}: {exc}") from None


def load_mesh(path: str | os.PathLike, weld: bool | None = None) -> Mesh:
    """Read an OBJ, PLY, STL, OFF, glTF, GLB or mesh ``.npz`` file and validate it.

    Polygons are triangulated (fan), triangle strips unrolled; colours, materials,
    textures and texture coordinates fill the Mesh's appearance fields. ``weld`` merges
    vertices of exactly equal position (default: STL and glTF only). Raises
    :class:`MeshError` with the reason for any unreadable, empty, non-triangle,
    non-finite, out-of-range or oversized input.
    """
    return read_mesh(path, weld)[0]
