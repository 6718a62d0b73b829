"""OBJ reading: ``v`` (with optional ``r g b`` colours), ``vt``, ``f`` polygons (fan
triangulated; ``v``, ``v/vt``, ``v//vn``, ``v/vt/vn``; negative indices count back from
the last vertex so far), ``usemtl`` and ``mtllib`` (:mod:`meshlab_vis.io.mtl`).

Lines are split once in a loop; the numbers of all lines of a kind are converted together
by numpy. Index 0 (OBJ counts from 1) and out-of-range indices are refused with their line
number.
"""

from __future__ import annotations

import warnings
from itertools import repeat
from pathlib import Path

import numpy as np

from meshlab_vis.errors import MeshError, MeshWarning
from meshlab_vis.io.mtl import parse_mtl
from meshlab_vis.io.polygons import fan_triangles
from meshlab_vis.mesh import as_material

_MISSING = np.iinfo(np.int64).min  # an absent vt / vn in a face corner


def decode_text(data: bytes, kind: str) -> str:
    """UTF-8 text of a file (a BOM is dropped); MeshError naming the first bad line."""
    if b"\x00" in data[:4096]:
        raise MeshError(f"binary data in a text {kind} file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise MeshError(f"{kind} line {line} is not UTF-8 text (byte {exc.start}); is this a text {kind} file?") from None


def _numbers(tokens: list[str], dtype, what: str, lines: list[int], counts: np.ndarray):
    """``tokens`` as one array; a bad token is reported with the line it came from."""
    try:
        return np.fromiter(map(float if dtype is np.float64 else int, tokens), dtype, len(tokens))
    except (ValueError, OverflowError):
        owner = np.repeat(np.arange(len(lines)), counts)
        for i, tok in enumerate(tokens):
            try:
                np.array((float if dtype is np.float64 else int)(tok), dtype)
            except (ValueError, OverflowError):
                raise MeshError(f"OBJ line {lines[owner[i]]}: {what} {tok!r} is not a number") from None
        raise MeshError(f"OBJ {what}s hold something that is not a number") from None


def _corner_fields(tokens: list[str], lines: list[int], counts: np.ndarray) -> np.ndarray:
    """(k, 3) int64 of v, vt, vn per face corner (``_MISSING`` where absent)."""
    n = len(tokens)
    slashes = np.fromiter(map(str.count, tokens, repeat("/")), np.int64, n)
    doubles = np.fromiter(map(str.count, tokens, repeat("//")), np.int64, n)
    s, d = (int(slashes[0]), int(doubles[0])) if n else (0, 0)
    if n and (slashes == s).all() and (doubles == d).all() and (s, d) in ((0, 0), (1, 0), (2, 1), (2, 0)):
        # One form for every corner: v, v/vt, v//vn or v/vt/vn.
        fields = 1 + s - d
        flat = " ".join(tokens).replace("//", " ").replace("/", " ").split()
        if len(flat) == n * fields:
            values = _numbers(flat, np.int64, "index", lines, counts * fields).reshape(n, fields)
            out = np.full((n, 3), _MISSING, np.int64)
            out[:, 0] = values[:, 0]
            if (s, d) == (1, 0) or (s, d) == (2, 0):
                out[:, 1] = values[:, 1]
            if s == 2:
                out[:, 2] = values[:, -1]
            return out
    out = np.full((n, 3), _MISSING, np.int64)  # mixed forms: corner by corner
    owner = np.repeat(np.arange(len(lines)), counts)
    for i, tok in enumerate(tokens):
        parts = tok.split("/")
        if len(parts) > 3 or not parts[0]:
            raise MeshError(f"OBJ line {lines[owner[i]]}: face corner {tok!r} is not v, v/vt, v//vn or v/vt/vn")
        for j, p in enumerate(parts):
            if p:
                try:
                    out[i, j] = int(p)
                except (ValueError, OverflowError):
                    raise MeshError(f"OBJ line {lines[owner[i]]}: face corner {tok!r} is not a number") from None
    return out


def _resolve(idx: np.ndarray, defined: np.ndarray, what: str, lines: np.ndarray) -> np.ndarray:
    """1-based / negative OBJ indices -> 0-based; ``defined`` is how many elements were
    defined before each corner's line."""
    zero = idx == 0
    if zero.any():
        line = int(lines[np.argmax(zero)])
        raise MeshError(f"OBJ line {line}: {what} index 0 (OBJ counts from 1; the file is corrupt)")
    out = np.where(idx > 0, idx - 1, defined + idx)
    bad = (out < 0) | (out >= defined)
    if bad.any():
        i = int(np.argmax(bad))
        raise MeshError(f"OBJ line {int(lines[i])}: {what} index {int(idx[i])} refers to a {what} not defined "
                        f"before it (only {int(defined[i]):,} are); the file is corrupt or truncated")
    return out


def read_obj(data: bytes, base_dir: Path | None = None) -> dict:
    """Parse an OBJ file's bytes into the arrays of :func:`~meshlab_vis.mesh.as_mesh`,
    reading its ``mtllib`` files and their textures under ``base_dir`` (None: no other
    file is read)."""
    text = decode_text(data, "OBJ").replace("\\\r\n", " ").replace("\\\n", " ")
    v_tok, v_cnt, v_line = [], [], []
    vt_tok, vt_cnt, vt_line = [], [], []
    f_tok, f_cnt, f_line = [], [], []
    f_nv, f_nvt = [], []  # vertices and texture coordinates defined before each face
    f_mat, mat_names, mat_index = [], [], {}
    current = -1
    mtllibs = []
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        key = parts[0]
        if key == "v":
            v_tok += parts[1:]
            v_cnt.append(len(parts) - 1)
            v_line.append(number)
        elif key == "f":
            f_tok += parts[1:]
            f_cnt.append(len(parts) - 1)
            f_line.append(number)
            f_nv.append(len(v_cnt))
            f_nvt.append(len(vt_cnt))
            f_mat.append(current)
        elif key == "vt":
            vt_tok += parts[1:3] + ["0"] * (2 - len(parts[1:3]))
            vt_cnt.append(2)
            vt_line.append(number)
        elif key == "usemtl":
            name = line.split(None, 1)[1].strip() if len(parts) > 1 else ""
            if name not in mat_index:
                mat_index[name] = len(mat_names)
                mat_names.append(name)
            current = mat_index[name]
        elif key == "mtllib" and len(parts) > 1:
            mtllibs.append((number, line.split(None, 1)[1].strip()))
    if not f_cnt:
        raise MeshError("contains no triangles (no 'f' lines: a point cloud or lines only?); a triangle mesh is needed")
    v_cnt = np.asarray(v_cnt, np.int64)
    if v_cnt.size and v_cnt.min() < 3:
        raise MeshError(f"OBJ line {v_line[int(np.argmin(v_cnt))]}: a vertex needs x y z")
    flat = _numbers(v_tok, np.float64, "coordinate", v_line, v_cnt)
    start = np.concatenate([[0], np.cumsum(v_cnt)[:-1]]).astype(np.int64)
    out = {"V": flat[start[:, None] + np.arange(3)] if v_cnt.size else np.zeros((0, 3))}
    coloured = v_cnt >= 6
    if coloured.any():
        rgb = np.ones((v_cnt.size, 4))
        pick = np.nonzero(coloured)[0]
        rgb[pick, :3] = flat[start[pick, None] + np.arange(3, 6)]
        with_alpha = pick[v_cnt[pick] >= 7]
        rgb[with_alpha, 3] = flat[start[with_alpha] + 6]
        if not np.isfinite(rgb).all():
            raise MeshError("OBJ vertex colours hold NaN or infinite values")
        if rgb[pick, :3].max() > 1.0:  # some exporters write 0..255
            rgb[pick, :3] /= 255.0
        out["colors"] = np.clip(rgb, 0.0, 1.0)

    f_cnt = np.asarray(f_cnt, np.int64)
    short = np.nonzero(f_cnt < 3)[0]
    if short.size:
        raise MeshError(f"OBJ line {f_line[int(short[0])]}: a face needs at least 3 corners")
    corners = _corner_fields(f_tok, f_line, f_cnt)
    corner_line = np.repeat(np.asarray(f_line, np.int64), f_cnt)
    v = _resolve(corners[:, 0], np.repeat(np.asarray(f_nv, np.int64), f_cnt), "vertex", corner_line)
    tris = fan_triangles(f_cnt)
    out["F"] = v[tris]
    has_vt = corners[:, 1] != _MISSING
    if has_vt.any() and vt_cnt:
        uv = _numbers(vt_tok, np.float64, "texture coordinate", vt_line, np.full(len(vt_cnt), 2)).reshape(-1, 2)
        defined = np.repeat(np.asarray(f_nvt, np.int64), f_cnt)
        vt = np.full(len(corners), uv.shape[0], np.int64)  # corners without vt -> an appended (0, 0)
        vt[has_vt] = _resolve(corners[has_vt, 1], defined[has_vt], "texture coordinate", corner_line[has_vt])
        out["UV"] = np.concatenate([uv, np.zeros((1, 2))]) if not has_vt.all() else uv
        out["FUV"] = vt[tris]
    if mat_names:
        out["materials"], out["face_material"] = _materials(mtllibs, base_dir, mat_names, np.asarray(f_mat), f_cnt - 2)
    return out


def _materials(mtllibs, base_dir, names: list[str], face_mat: np.ndarray, tris_per_face: np.ndarray):
    """The used materials in order of first use (from the MTL files; a plain white one for
    a name no MTL defines, and for the faces before the first ``usemtl``)."""
    library = {}
    for line, rest in mtllibs:
        for name in _library_names(base_dir, rest):
            path = base_dir / name if base_dir is not None else None
            if path is None or not _is_file(path):
                warnings.warn(f"material library '{name}' (OBJ line {line}) not found"
                              + (f" in {base_dir}" if base_dir is not None else "")
                              + "; loading the mesh without its materials", MeshWarning, stacklevel=3)
                continue
            try:
                data = path.read_bytes()
            except OSError as exc:
                raise MeshError(f"material library {path} cannot be read ({exc.strerror})") from None
            try:
                library.update(parse_mtl(decode_text(data, "MTL"), path.parent))
            except MeshError as exc:
                raise MeshError(f"{path}: {exc}") from None
    materials = [library.get(n) or as_material(n) for n in names]
    if (face_mat < 0).any():  # faces before the first usemtl: a default material first
        materials = [as_material("")] + materials
        face_mat = face_mat + 1
    return materials, np.repeat(face_mat, tris_per_face).astype(np.int32)


def _library_names(base_dir: Path | None, rest: str) -> list[str]:
    """The files an ``mtllib`` line names: the whole rest of the line when such a file
    exists (a name with spaces), else its words."""
    if base_dir is not None and _is_file(base_dir / rest):
        return [rest]
    return rest.split()


def _is_file(path: Path) -> bool:
    try:
        return path.is_file()
    except (OSError, ValueError):  # a name this system cannot hold (too long, a NUL byte)
        return False
