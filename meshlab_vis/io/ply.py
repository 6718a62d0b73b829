"""PLY (ASCII, binary little and big endian) with plyfile.

Reads ``vertex`` positions, normals (``nx ny nz``), colours (``red green blue [alpha]``,
``r g b [a]``, ``diffuse_red ...``; any integer type scaled by its range, or floats in
0..1), texture coordinates (``s t``, ``u v``, ``texture_u texture_v``, ...), faces as lists
of any integer type (``vertex_indices`` / ``vertex_index``, polygons fan triangulated,
with an optional per-face ``texcoord`` list of 2 values per corner), triangle strips
(``element tristrips``, ``-1`` restarts a strip) and a ``comment TextureFile NAME``
base-colour texture. Every element count is checked against the bytes after the header
before anything is allocated.
"""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np

from meshlab_vis.errors import MeshError
from meshlab_vis.io.polygons import fan_triangles, strip_triangles
from meshlab_vis.io.textures import load_texture_file
from meshlab_vis.mesh import as_material

#: Property names of each vertex attribute, in order of preference.
COLOR_NAMES = (("red", "green", "blue", "alpha"), ("r", "g", "b", "a"),
               ("diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"))
UV_NAMES = (("s", "t"), ("u", "v"), ("texture_u", "texture_v"), ("texture_s", "texture_t"))
NORMAL_NAMES = ("nx", "ny", "nz")
INDEX_NAMES = ("vertex_indices", "vertex_index")
#: List lengths tried first for plyfile's memory-mapped fast path (triangles).
_FIXED_LISTS = {"vertex_indices": 3, "vertex_index": 3, "texcoord": 6}


def _header(data: bytes):
    """plyfile's parse of the header and the offset of the body."""
    import plyfile

    end = data.find(b"end_header")
    if end < 0:
        raise MeshError("PLY header without 'end_header': the file is truncated or not a PLY file")
    newline = data.find(b"\n", end)
    body = len(data) if newline < 0 else newline + 1
    try:
        header = plyfile.PlyData._parse_header(io.BytesIO(data[:body]))
    except UnicodeDecodeError:
        raise MeshError("the PLY header is not ASCII text") from None
    except (plyfile.PlyParseError, ValueError) as exc:  # plyfile's ValueErrors: duplicate names, bad types
        raise MeshError(f"bad PLY header ({exc})") from None
    return header, body


def _check_counts(header, available: int) -> None:
    """Refuse element counts the bytes after the header cannot hold (before any allocation)."""
    needed = 0
    for element in header.elements:
        if element.count < 0:
            raise MeshError(f"PLY element '{element.name}' has a negative count ({element.count})")
        if header.text:
            row = max(2 * len(element.properties), 1)  # one digit and a separator per value
        else:
            row = 0
            for prop in element.properties:
                if hasattr(prop, "len_dtype"):
                    row += np.dtype(prop.len_dtype).itemsize  # an empty list
                else:
                    row += np.dtype(prop.val_dtype).itemsize
            row = max(row, 1)
        needed += element.count * row
        if needed > available:
            raise MeshError(
                f"PLY declares {element.count:,} '{element.name}' elements (at least {element.count * row:,} "
                f"bytes) but only {available:,} bytes follow the header; the file is truncated or corrupt")


def read_ply(data: bytes, base_dir: Path | None = None, path: Path | None = None) -> dict:
    """Parse a PLY file's bytes into the arrays of :func:`~meshlab_vis.mesh.as_mesh`.

    ``path`` (the same file on disk) lets plyfile memory-map fixed-size binary rows;
    ``base_dir`` is where a ``TextureFile`` comment's image is looked for.
    """
    import plyfile

    if not data.startswith(b"ply"):
        raise MeshError("not a PLY file (it does not start with 'ply')")
    header, body = _header(data)
    _check_counts(header, len(data) - body)
    names = {e.name for e in header.elements}
    fixed = {
        e.name: {p.name: _FIXED_LISTS[p.name] for p in e.properties if hasattr(p, "len_dtype") and p.name in _FIXED_LISTS}
        for e in header.elements if e.name == "face"
    }
    try:
        with warnings.catch_warnings():
            # plyfile reads an ASCII list of length 0 with numpy's loadtxt, which warns
            # that it got no data; the empty face is refused below.
            warnings.filterwarnings("ignore", message="loadtxt: input contained no data", category=UserWarning)
            ply = _read(plyfile, data, path, fixed)
    except plyfile.PlyParseError as exc:
        raise MeshError(f"malformed PLY data ({exc})") from None
    except (ValueError, TypeError, UnicodeDecodeError, OverflowError, IndexError) as exc:
        raise MeshError(f"malformed PLY data ({type(exc).__name__}: {exc})") from None
    if "vertex" not in names:
        raise MeshError("PLY file without a 'vertex' element")
    vertex = ply["vertex"].data
    lists = {p.name for p in ply["vertex"].properties if hasattr(p, "len_dtype")}
    if lists & {"x", "y", "z"}:
        raise MeshError(f"PLY vertex position(s) {', '.join(sorted(lists & set('xyz')))} declared as lists; "
                        "positions must be scalar properties")
    # Per-vertex attributes are scalars: list properties of the vertex are read past.
    fields = tuple(n for n in (vertex.dtype.names or ()) if n not in lists)
    if not all(c in fields for c in "xyz"):
        raise MeshError(f"PLY 'vertex' element lacks x, y, z (it has {', '.join(fields) or 'nothing'})")
    out = {"V": np.stack([np.asarray(vertex[c], np.float64) for c in "xyz"], axis=1)}
    F, corner_uv = _faces(ply, names)
    out["F"] = F
    if all(n in fields for n in NORMAL_NAMES):
        N = np.stack([np.asarray(vertex[c], np.float64) for c in NORMAL_NAMES], axis=1)
        if np.isfinite(N).all():
            out["N"] = N
    colors = _vertex_colors(vertex, fields)
    if colors is not None:
        out["colors"] = colors
    if corner_uv is not None:
        out["UV"], out["FUV"] = corner_uv, np.arange(corner_uv.shape[0]).reshape(-1, 3)
    else:
        for u, v in UV_NAMES:
            if u in fields and v in fields:
                out["UV"] = np.stack([np.asarray(vertex[u], np.float64), np.asarray(vertex[v], np.float64)], axis=1)
                out["FUV"] = F
                break
    texture_names = [c.split(None, 1)[1].strip() for c in ply.comments
                     if c.split(None, 1)[:1] == ["TextureFile"] and len(c.split(None, 1)) == 2]
    if texture_names and "UV" in out:
        texture = load_texture_file(base_dir, texture_names[0], "the PLY file's TextureFile comment")
        out["materials"] = [as_material(Path(texture_names[0]).stem, texture=texture, texture_source=texture_names[0])]
    return out


def _read(plyfile, data: bytes, path: Path | None, fixed: dict):
    """plyfile's read: memory-mapped rows of the fixed list lengths ``fixed`` first when
    the file is on disk, row by row when a list has another length."""
    try:
        return plyfile.PlyData.read(str(path) if path is not None else io.BytesIO(data), known_list_len=fixed)
    except plyfile.PlyElementParseError:
        if not any(fixed.values()):
            raise
        # Polygons of several sizes (or a short file): plyfile reads row by row and
        # says where it stopped.
        return plyfile.PlyData.read(io.BytesIO(data))


def _indices(element, what: str):
    for name in INDEX_NAMES:
        if name in (element.data.dtype.names or ()):
            return element.data[name]
    raise MeshError(f"PLY '{what}' element has no vertex_indices list")


def _flat(lists, what: str) -> tuple[np.ndarray, np.ndarray]:
    """The rows of a list property as one int64 array and the length of each row."""
    if lists.dtype != object:  # memory-mapped rows of one length
        rows = np.asarray(lists)
        counts = np.full(rows.shape[0], rows.shape[1] if rows.ndim == 2 else 0, np.int64)
        flat = rows.reshape(-1)
    else:
        counts = np.fromiter(map(len, lists), np.int64, len(lists))
        flat = np.concatenate(list(lists)) if len(lists) else np.zeros(0)
    if flat.size and not np.issubdtype(flat.dtype, np.integer):
        if not np.all(np.isfinite(flat)) or not np.all(np.mod(flat, 1) == 0):
            raise MeshError(f"PLY {what} indices are not whole numbers")
    return np.asarray(flat, np.int64), counts


def _faces(ply, names) -> tuple[np.ndarray, np.ndarray | None]:
    """Triangles of the ``face`` and ``tristrips`` elements, and per-corner UVs of a face
    ``texcoord`` list when every face has one for each corner."""
    parts, corner_uv = [], None
    if "face" in names and ply["face"].count:
        face = ply["face"]
        flat, counts = _flat(_indices(face, "face"), "face")
        if counts.size and counts.min() < 3:
            bad = int(np.argmax(counts < 3))
            raise MeshError(f"PLY face {bad} has {int(counts[bad])} corners; a face needs at least 3")
        corners = fan_triangles(counts)
        parts.append(flat[corners])
        if "texcoord" in (face.data.dtype.names or ()):
            tc = face.data["texcoord"]
            tflat = np.asarray(np.concatenate(list(tc)) if tc.dtype == object else np.asarray(tc).ravel(), np.float64)
            if tflat.size == 2 * flat.size:
                uv = tflat.reshape(-1, 2)
                corner_uv = uv[corners.ravel()]
    if "tristrips" in names and ply["tristrips"].count:
        flat, _ = _flat(_indices(ply["tristrips"], "tristrips"), "tristrips")
        parts.append(strip_triangles(flat))
        if corner_uv is not None:  # strips carry no texcoords: they get (0, 0)
            corner_uv = np.concatenate([corner_uv, np.zeros((3 * parts[-1].shape[0], 2))])
    if not parts or sum(p.shape[0] for p in parts) == 0:
        raise MeshError("contains no triangles (no 'face' or 'tristrips' element): a point cloud? "
                        "A triangle mesh is needed")
    return np.concatenate(parts), corner_uv


def _vertex_colors(vertex, fields) -> np.ndarray | None:
    for names in COLOR_NAMES:
        if all(n in fields for n in names[:3]):
            used = [n for n in names if n in fields]
            cols = [np.asarray(vertex[n]) for n in used]
            dtype = np.result_type(*cols)
            c = np.stack(cols, axis=1)
            if np.issubdtype(dtype, np.integer):
                top = float(np.iinfo(dtype).max) if dtype.kind == "u" else 255.0
                c = c.astype(np.float64) / top
            c = np.asarray(c, np.float64)
            if not np.isfinite(c).all():
                raise MeshError("PLY vertex colours hold NaN or infinite values")
            return np.clip(c, 0.0, 1.0)
    return None
