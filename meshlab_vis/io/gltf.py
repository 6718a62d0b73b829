"""glTF 2.0 binary (``.glb``) export of an LOD with its tangent-space normal map and,
when the input had colour, its baked base-colour map.

The LOD's attributes are per corner (UV seams and tangent frames split vertices), so every
face corner becomes its own glTF vertex: exact, and cheap for the few hundred triangles of
an LOD. The file carries POSITION, NORMAL, TANGENT (xyz + handedness w, bitangent =
w * cross(N, T) as the baker builds it), TEXCOORD_0 and a material whose
``normalTexture`` is the baked map as an embedded PNG (linear, as glTF reads normal maps)
and whose ``baseColorTexture`` is the base-colour map (sRGB-encoded, as glTF reads base
colours; with alpha, ``alphaMode`` BLEND). glTF's texture origin is the top
left corner, so v becomes 1 - v; the PNG's top row is v = 1 (``io.images.save_map``),
so both flips cancel and the image is the one the renderer samples.

Pure functions: :func:`gltf_buffers` builds the JSON document and binary chunk,
:func:`pack_glb` / :func:`unpack_glb` frame them, :func:`read_glb_mesh` reads the
attributes back (used by the tests and useful for checking exported files).
"""

from __future__ import annotations

import io
import json
import os
import struct
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import MATERIALS
from meshlab_vis.errors import MeshError, OutputError
from meshlab_vis.io.images import map_png, png_has_alpha
from meshlab_vis.mesh import Mesh

GLB_MAGIC = 0x46546C67  # "glTF"
CHUNK_JSON = 0x4E4F534A  # "JSON"
CHUNK_BIN = 0x004E4942  # "BIN\0"
FLOAT = 5126
UNSIGNED_INT = 5125
ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963

#: glTF accessor types by component count.
_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}


def corner_attributes(mesh: Mesh) -> dict[str, np.ndarray]:
    """Per-corner vertex attributes of a mesh with UVs, normals and tangents.

    Returns
    -------
    dict
        ``POSITION (3m, 3)``, ``NORMAL (3m, 3)``, ``TANGENT (3m, 4)``, ``TEXCOORD_0
        (3m, 2)`` float32 (v flipped to glTF's top-left origin) and ``indices (3m,)``
        uint32.
    """
    if not mesh.has_uv or mesh.tangents is None or mesh.N is None:
        raise MeshError("glTF export needs an LOD with UVs, normals and tangents; run the pipeline first")
    F = mesh.F
    uv = mesh.UV[mesh.FUV].reshape(-1, 2).astype(np.float64)
    uv[:, 1] = 1.0 - uv[:, 1]
    normals = mesh.N[F].reshape(-1, 3)
    normals = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-30)
    tangents = mesh.tangents.reshape(-1, 4).astype(np.float64)
    # glTF requires unit xyz and w exactly +-1.
    tangents[:, :3] /= np.maximum(np.linalg.norm(tangents[:, :3], axis=1, keepdims=True), 1e-30)
    tangents[:, 3] = np.where(tangents[:, 3] < 0, -1.0, 1.0)
    return {
        "POSITION": np.ascontiguousarray(mesh.V[F].reshape(-1, 3), np.float32),
        "NORMAL": np.ascontiguousarray(normals, np.float32),
        "TANGENT": np.ascontiguousarray(tangents, np.float32),
        "TEXCOORD_0": np.ascontiguousarray(uv, np.float32),
        "indices": np.arange(3 * mesh.n_faces, dtype=np.uint32),
    }


def _pad4(data: bytes, fill: bytes = b"\0") -> bytes:
    return data + fill * (-len(data) % 4)


def gltf_buffers(mesh: Mesh, normal_png: bytes, *, base_color=MATERIALS.surface_color,
                 name: str = "lod", basecolor_png: bytes | None = None, alpha: bool = False) -> tuple[dict, bytes]:
    """The glTF document and its binary buffer for ``mesh`` with a normal map.

    Parameters
    ----------
    mesh : Mesh
        With per-corner UVs, normals and tangents (an LOD from the pipeline).
    normal_png : bytes
        The tangent-space normal map, PNG, top row = v = 1, OpenGL (+Y) convention.
    base_color : (3,) float, linear RGB (white when ``basecolor_png`` is given)
    basecolor_png : bytes, optional
        The base-colour map, PNG, sRGB-encoded, top row = v = 1.
    alpha : bool
        The base-colour map has an alpha channel that matters (``alphaMode`` BLEND).

    Returns
    -------
    doc : dict
        The JSON document (``buffers[0]`` is the GLB binary chunk).
    binary : bytes
    """
    attrs = corner_attributes(mesh)
    blob = io.BytesIO()
    views, accessors = [], []

    def add_view(data: bytes, target: int | None) -> int:
        offset = blob.tell()
        blob.write(_pad4(data))
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        views.append(view)
        return len(views) - 1

    def add_accessor(arr: np.ndarray, component: int, target: int, with_bounds: bool = False) -> int:
        comps = 1 if arr.ndim == 1 else arr.shape[1]
        acc = {"bufferView": add_view(arr.tobytes(), target), "componentType": component,
               "count": int(arr.shape[0]), "type": _TYPES[comps]}
        if with_bounds:  # required for POSITION
            acc["min"] = arr.min(axis=0).astype(float).tolist()
            acc["max"] = arr.max(axis=0).astype(float).tolist()
        accessors.append(acc)
        return len(accessors) - 1

    attributes = {key: add_accessor(attrs[key], FLOAT, ARRAY_BUFFER, with_bounds=key == "POSITION")
                  for key in ("POSITION", "NORMAL", "TANGENT", "TEXCOORD_0")}
    indices = add_accessor(attrs["indices"], UNSIGNED_INT, ELEMENT_ARRAY_BUFFER)
    images = [{"bufferView": add_view(normal_png, None), "mimeType": "image/png", "name": f"{name}_normal"}]
    r, g, b = (float(c) for c in base_color)
    pbr = {"baseColorFactor": [r, g, b, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6}
    material = {"name": name, "pbrMetallicRoughness": pbr, "normalTexture": {"index": 0, "texCoord": 0, "scale": 1.0}}
    if basecolor_png is not None:
        images.append({"bufferView": add_view(basecolor_png, None), "mimeType": "image/png",
                       "name": f"{name}_basecolor"})
        pbr["baseColorFactor"] = [1.0, 1.0, 1.0, 1.0]
        pbr["baseColorTexture"] = {"index": 1, "texCoord": 0}
        if alpha:
            material["alphaMode"] = "BLEND"
    doc = {
        "asset": {"version": "2.0", "generator": "meshlab_vis"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name, "primitives": [{"attributes": attributes, "indices": indices,
                                                   "material": 0, "mode": 4}]}],
        "materials": [material],
        # Linear filtering without mipmaps (9729) and clamping (33071) as the renderer does.
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 33071, "wrapT": 33071}],
        "images": images,
        "textures": [{"sampler": 0, "source": i} for i in range(len(images))],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": blob.tell()}],
    }
    return doc, blob.getvalue()


def pack_glb(doc: dict, binary: bytes) -> bytes:
    """Frame a document and its buffer as a GLB file (header, JSON chunk, BIN chunk)."""
    js = _pad4(json.dumps(doc, separators=(",", ":")).encode("utf-8"), b" ")
    bn = _pad4(binary)
    total = 12 + 8 + len(js) + 8 + len(bn)
    return b"".join([
        struct.pack("<III", GLB_MAGIC, 2, total),
        struct.pack("<II", len(js), CHUNK_JSON), js,
        struct.pack("<II", len(bn), CHUNK_BIN), bn,
    ])


def unpack_glb(data: bytes) -> tuple[dict, bytes]:
    """The JSON document and binary chunk of a GLB file's bytes."""
    if len(data) < 20:
        raise MeshError("not a GLB file: shorter than its header")
    magic, version, total = struct.unpack_from("<III", data, 0)
    if magic != GLB_MAGIC or version != 2 or total != len(data):
        raise MeshError("not a glTF 2.0 binary file (bad magic, version or length)")
    js_len, js_type = struct.unpack_from("<II", data, 12)
    if js_type != CHUNK_JSON:
        raise MeshError("GLB file without a JSON chunk first")
    doc = json.loads(data[20:20 + js_len].decode("utf-8"))
    binary = b""
    offset = 20 + js_len
    if offset + 8 <= len(data):
        bn_len, bn_type = struct.unpack_from("<II", data, offset)
        if bn_type == CHUNK_BIN:
            binary = data[offset + 8:offset + 8 + bn_len]
    return doc, binary


def _accessor_array(doc: dict, binary: bytes, index: int) -> np.ndarray:
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    dtype = {FLOAT: np.float32, UNSIGNED_INT: np.uint32}[acc["componentType"]]
    comps = {v: k for k, v in _TYPES.items()}[acc["type"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    arr = np.frombuffer(binary, dtype=dtype, count=acc["count"] * comps, offset=start)
    return arr.reshape(acc["count"], comps) if comps > 1 else arr


def read_glb_mesh(data: bytes) -> dict:
    """Attributes, indices and the map PNGs of the first primitive of a GLB file.

    Returns
    -------
    dict
        The attribute arrays by glTF name, ``indices``, ``normal_png`` (bytes),
        ``basecolor_png`` (bytes, or None without a base-colour texture) and the
        ``document``.
    """
    doc, binary = unpack_glb(data)
    prim = doc["meshes"][0]["primitives"][0]
    out = {name: _accessor_array(doc, binary, idx) for name, idx in prim["attributes"].items()}
    out["indices"] = _accessor_array(doc, binary, prim["indices"])
    material = doc["materials"][prim["material"]]

    def png(texture_info):
        image = doc["images"][doc["textures"][texture_info["index"]]["source"]]
        view = doc["bufferViews"][image["bufferView"]]
        return binary[view.get("byteOffset", 0):view.get("byteOffset", 0) + view["byteLength"]]

    out["normal_png"] = png(material["normalTexture"])
    base = material.get("pbrMetallicRoughness", {}).get("baseColorTexture")
    out["basecolor_png"] = None if base is None else png(base)
    out["document"] = doc
    return out


def write_glb(path: str | os.PathLike, mesh: Mesh, normal_rgb: np.ndarray | bytes, *,
              base_color=MATERIALS.surface_color, basecolor_rgb: np.ndarray | bytes | None = None) -> Path:
    """Write ``mesh`` with its normal map (``normal_rgb`` (h, w, 3) in [0, 1] or uint8,
    indexed ``[y, x]`` with y growing with v, as the bake stores it) and optionally its
    base-colour map (``basecolor_rgb`` (h, w, 3 or 4) sRGB-encoded, same indexing; 4
    channels: alpha) to a ``.glb``, atomically. Either map may be given as its PNG file's
    bytes instead (``io.images.map_png``), so a map written beside the model is encoded once."""
    path = Path(path)
    if path.suffix.lower() != ".glb":
        raise OutputError(f"{path}: the glTF export writes a binary .glb file; use that suffix")
    png = normal_rgb if isinstance(normal_rgb, bytes) else map_png(normal_rgb)
    base_png = basecolor_rgb if basecolor_rgb is None or isinstance(basecolor_rgb, bytes) else map_png(basecolor_rgb)
    alpha = base_png is not None and png_has_alpha(base_png)
    data = pack_glb(*gltf_buffers(mesh, png, base_color=base_color, name=path.stem or "lod",
                                  basecolor_png=base_png, alpha=alpha))
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
