"""glTF 2.0 reading (``.gltf`` + ``.bin`` + images, and ``.glb``).

Every triangle primitive (strips and fans converted) of the default scene, with the node
transforms applied (``matrix`` or TRS, nested), becomes part of one mesh; each glTF
material becomes a :class:`~meshlab_vis.mesh.Material` (``baseColorFactor`` and the
``baseColorTexture`` image, read with its ``TEXCOORD_n``), and ``COLOR_0`` (float or
normalized unsigned bytes / shorts, RGB or RGBA, linear light) becomes sRGB-encoded vertex
colours. Accessors may be strided, sparse or quantized (``KHR_mesh_quantization``).
Draco and meshopt compression, and files that require other extensions, are refused by
name; point and line primitives are refused (or left out, with a warning, beside
triangles).

The JSON is read with the standard library and every field is checked here: every count
and offset is checked against its buffer before an array is made.
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
import urllib.parse
import warnings
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import MAX_FACES, MAX_FILE_BYTES
from meshlab_vis.errors import MeshError, MeshWarning
from meshlab_vis.io.srgb import linear_to_srgb
from meshlab_vis.io.gltf import CHUNK_BIN, CHUNK_JSON, GLB_MAGIC
from meshlab_vis.io.polygons import fan_triangles, strip_triangles
from meshlab_vis.io.textures import decode_texture, load_texture_file
from meshlab_vis.mesh import as_material

COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
MODES = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 4: "TRIANGLES", 5: "TRIANGLE_STRIP",
         6: "TRIANGLE_FAN"}
COMPRESSION = ("KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_meshopt_compression")
#: Required extensions that do not change what is read here.
HARMLESS = {"KHR_mesh_quantization", "KHR_materials_unlit", "KHR_materials_emissive_strength",
            "KHR_materials_ior", "KHR_materials_specular", "KHR_materials_clearcoat", "KHR_materials_sheen",
            "KHR_materials_transmission", "KHR_materials_volume", "KHR_lights_punctual"}
#: A bufferView-less (all zero) accessor may be this many times the input's bytes at most.
ZERO_ACCESSOR_FACTOR = 16


def split_glb(data: bytes) -> tuple[bytes, bytes | None]:
    """The JSON and BIN chunks of a GLB file (the BIN chunk may be absent)."""
    if len(data) < 20:
        raise MeshError("not a GLB file: shorter than its 20-byte header")
    magic, version, total = struct.unpack_from("<III", data, 0)
    if magic != GLB_MAGIC:
        raise MeshError("not a GLB file (it does not start with 'glTF')")
    if version != 2:
        raise MeshError(f"GLB version {version}; only glTF 2.0 is supported")
    if total > len(data):
        raise MeshError(f"GLB header declares {total:,} bytes but the file has {len(data):,}; it is truncated")
    js_len, js_type = struct.unpack_from("<II", data, 12)
    if js_type != CHUNK_JSON or 20 + js_len > total:
        raise MeshError("GLB file without a complete JSON chunk first")
    binary = None
    offset = 20 + js_len + (-js_len % 4)
    if offset + 8 <= total:
        bn_len, bn_type = struct.unpack_from("<II", data, offset)
        if bn_type == CHUNK_BIN:
            if offset + 8 + bn_len > total:
                raise MeshError("GLB BIN chunk runs past the end of the file; it is truncated")
            binary = data[offset + 8:offset + 8 + bn_len]
    return data[20:20 + js_len], binary


def _is(value, kind) -> bool:
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if kind is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    return isinstance(value, kind)


class _Document:
    """A parsed glTF JSON document with checked access to its parts."""

    def __init__(self, doc, binary: bytes | None, base_dir: Path | None, input_bytes: int):
        if not isinstance(doc, dict):
            raise MeshError("the glTF JSON is not an object")
        self.doc, self.binary, self.base_dir = doc, binary, base_dir
        self.input_bytes = input_bytes
        self._buffers: dict[int, bytes] = {}

    def field(self, obj: dict, key: str, kind, default=None, where: str = ""):
        value = obj.get(key, default)
        if value is default and key not in obj:
            return default
        if not _is(value, kind):
            raise MeshError(f"glTF {where or 'object'}: '{key}' should be {kind.__name__}, got {type(value).__name__}")
        if kind is int and value < 0:
            raise MeshError(f"glTF {where or 'object'}: '{key}' is negative ({value})")
        return value

    def item(self, kind: str, index) -> dict:
        items = self.doc.get(kind, [])
        if not isinstance(items, list):
            raise MeshError(f"glTF '{kind}' is not a list")
        if not _is(index, int) or not 0 <= index < len(items):
            raise MeshError(f"glTF refers to {kind}[{index}], but the file has {len(items)}")
        obj = items[index]
        if not isinstance(obj, dict):
            raise MeshError(f"glTF {kind}[{index}] is not an object")
        return obj

    def uri_bytes(self, uri: str, what: str) -> bytes | None:
        """Bytes of a data URI, or of a file next to the glTF (None when no folder)."""
        if uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            if not head.endswith(";base64"):
                return urllib.parse.unquote_to_bytes(payload)
            try:
                return base64.b64decode(payload, validate=False)
            except (binascii.Error, ValueError):
                raise MeshError(f"glTF {what}: its data URI is not valid base64") from None
        if self.base_dir is None:
            return None
        path = self.base_dir / urllib.parse.unquote(uri)
        try:
            # Only regular files of a sane size: a device or a FIFO would never end.
            if not path.is_file() or path.stat().st_size > MAX_FILE_BYTES:
                return None
            return path.read_bytes()
        except (OSError, ValueError):
            return None

    def buffer(self, index) -> bytes:
        if index in self._buffers:
            return self._buffers[index]
        buf = self.item("buffers", index)
        length = self.field(buf, "byteLength", int, where=f"buffers[{index}]")
        uri = self.field(buf, "uri", str, where=f"buffers[{index}]")
        if uri is None:
            if index != 0 or self.binary is None:
                raise MeshError(f"glTF buffers[{index}] has no uri and there is no GLB BIN chunk for it")
            data = self.binary
        else:
            data = self.uri_bytes(uri, f"buffers[{index}]")
            if data is None:
                raise MeshError(f"glTF buffers[{index}]: file '{uri}' not found next to the glTF file")
            self.input_bytes += len(data)
        if length is not None and len(data) < length:
            raise MeshError(f"glTF buffers[{index}] declares {length:,} bytes but has {len(data):,}; truncated")
        self._buffers[index] = data
        return data

    def view_bytes(self, index) -> tuple[memoryview, int | None]:
        """The bytes of a buffer view and its stride (None when tightly packed)."""
        view = self.item("bufferViews", index)
        where = f"bufferViews[{index}]"
        data = self.buffer(self.field(view, "buffer", int, where=where))
        offset = self.field(view, "byteOffset", int, 0, where=where)
        length = self.field(view, "byteLength", int, where=where)
        if length is None:
            raise MeshError(f"glTF {where} has no byteLength")
        if offset + length > len(data):
            raise MeshError(f"glTF {where} runs past the end of its buffer ({offset + length:,} > {len(data):,} bytes)")
        return memoryview(data)[offset:offset + length], self.field(view, "byteStride", int, where=where)

    def _raw(self, view_index, offset: int, count: int, dtype: np.dtype, width: int, where: str) -> np.ndarray:
        data, stride = self.view_bytes(view_index)
        elem = dtype.itemsize * width
        stride = stride or elem
        if stride < elem:
            raise MeshError(f"glTF {where}: byteStride {stride} is smaller than its element ({elem} bytes)")
        end = offset + (stride * (count - 1) + elem if count else 0)
        if end > len(data):
            raise MeshError(f"glTF {where}: {count:,} elements need {end:,} bytes of a {len(data):,}-byte buffer view")
        raw = np.frombuffer(data, np.uint8, count=end - offset, offset=offset) if count else np.zeros(0, np.uint8)
        if stride != elem:
            raw = raw[(np.arange(count)[:, None] * stride + np.arange(elem)).ravel()]
        return raw.copy().view(dtype).reshape(count, width)

    def accessor(self, index, *, normalize: bool = True) -> np.ndarray:
        """An accessor's values, (count, width); normalized integers as floats when asked."""
        acc = self.item("accessors", index)
        where = f"accessors[{index}]"
        ctype = self.field(acc, "componentType", int, where=where)
        kind = self.field(acc, "type", str, where=where)
        count = self.field(acc, "count", int, where=where)
        if ctype not in COMPONENTS or kind not in WIDTH or count is None:
            raise MeshError(f"glTF {where}: unsupported componentType {ctype} / type {kind!r} (or no count)")
        dtype, width = np.dtype(COMPONENTS[ctype]).newbyteorder("<"), WIDTH[kind]
        view = acc.get("bufferView")
        if view is not None:
            values = self._raw(view, self.field(acc, "byteOffset", int, 0, where=where), count, dtype, width, where)
        else:
            if count * dtype.itemsize * width > ZERO_ACCESSOR_FACTOR * max(self.input_bytes, 1):
                raise MeshError(f"glTF {where}: {count:,} elements without data is far more than the file holds")
            values = np.zeros((count, width), dtype)
        sparse = self.field(acc, "sparse", dict, where=where)
        if sparse is not None:
            values = self._sparse(values, sparse, dtype, width, where)
        if self.field(acc, "normalized", bool, False, where=where) and normalize and dtype.kind in "iu":
            top = float(np.iinfo(dtype).max)
            return np.maximum(values.astype(np.float64) / top, -1.0)
        return values

    def _sparse(self, values, sparse: dict, dtype, width: int, where: str) -> np.ndarray:
        count = self.field(sparse, "count", int, where=where + ".sparse")
        ind = self.field(sparse, "indices", dict, where=where + ".sparse")
        val = self.field(sparse, "values", dict, where=where + ".sparse")
        if count is None or ind is None or val is None:
            raise MeshError(f"glTF {where}.sparse needs count, indices and values")
        ictype = self.field(ind, "componentType", int, where=where + ".sparse.indices")
        if ictype not in (5121, 5123, 5125):
            raise MeshError(f"glTF {where}.sparse.indices: componentType {ictype} is not an unsigned integer")
        idx = self._raw(ind.get("bufferView"), self.field(ind, "byteOffset", int, 0), count,
                        np.dtype(COMPONENTS[ictype]).newbyteorder("<"), 1, where + ".sparse.indices").ravel()
        new = self._raw(val.get("bufferView"), self.field(val, "byteOffset", int, 0), count, dtype, width,
                        where + ".sparse.values")
        if idx.size and int(idx.max()) >= values.shape[0]:
            raise MeshError(f"glTF {where}.sparse: index {int(idx.max())} outside its {values.shape[0]} elements")
        values = values.copy()
        values[idx.astype(np.int64)] = new
        return values

    def image(self, index, referrer: str) -> tuple[np.ndarray | None, str]:
        img = self.item("images", index)
        name = self.field(img, "name", str, "", where=f"images[{index}]") or f"images[{index}]"
        uri = self.field(img, "uri", str, where=f"images[{index}]")
        if uri is not None:
            if uri.startswith("data:"):
                return decode_texture(self.uri_bytes(uri, f"images[{index}]"), name), name
            return load_texture_file(self.base_dir, urllib.parse.unquote(uri), referrer), urllib.parse.unquote(uri)
        view = img.get("bufferView")
        if view is None:
            warnings.warn(f"glTF image {name} of {referrer} has neither uri nor bufferView; loading without it",
                          MeshWarning, stacklevel=2)
            return None, name
        data, _ = self.view_bytes(view)
        return decode_texture(bytes(data), name), name


def _node_matrix(doc: _Document, node: dict, where: str) -> np.ndarray:
    if "matrix" in node:
        m = node["matrix"]
        if not isinstance(m, list) or len(m) != 16 or not all(_is(x, float) for x in m):
            raise MeshError(f"glTF {where}: matrix needs 16 numbers")
        out = np.array(m, np.float64).reshape(4, 4).T  # column-major
    else:
        def vec(key, n, default):
            v = node.get(key, default)
            if not isinstance(v, list) or len(v) != n or not all(_is(x, float) for x in v):
                raise MeshError(f"glTF {where}: {key} needs {n} numbers")
            return np.array(v, np.float64)

        t, q, s = vec("translation", 3, [0, 0, 0]), vec("rotation", 4, [0, 0, 0, 1]), vec("scale", 3, [1, 1, 1])
        if not (np.isfinite(t).all() and np.isfinite(q).all() and np.isfinite(s).all()):
            raise MeshError(f"glTF {where}: its transform is not finite")
        norm = float(np.sqrt(np.sum(q * q)))
        x, y, z, w = q / norm if norm > 0 else (0.0, 0.0, 0.0, 1.0)
        r = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])
        out = np.eye(4)
        out[:3, :3] = r * s
        out[:3, 3] = t
    if not np.isfinite(out).all():
        raise MeshError(f"glTF {where}: its transform is not finite")
    return out


def _instances(doc: _Document) -> list[tuple[int, np.ndarray]]:
    """(mesh index, world matrix) of every node of the default scene that has a mesh."""
    nodes = doc.doc.get("nodes", [])
    if not isinstance(nodes, list):
        raise MeshError("glTF 'nodes' is not a list")
    scenes = doc.doc.get("scenes")
    if scenes:
        scene = doc.item("scenes", doc.field(doc.doc, "scene", int, 0, where="document"))
        roots = scene.get("nodes", [])
    else:  # no scene: every node that is no other node's child
        children = {c for n in nodes if isinstance(n, dict) for c in (n.get("children") or []) if _is(c, int)}
        roots = [i for i in range(len(nodes)) if i not in children]
    if not isinstance(roots, list):
        raise MeshError("glTF scene 'nodes' is not a list")
    out, seen = [], set()
    stack = [(r, np.eye(4)) for r in reversed(roots)]
    while stack:
        index, parent = stack.pop()
        node = doc.item("nodes", index)
        if index in seen:
            raise MeshError(f"glTF nodes[{index}] is reached twice (a cycle, or a node with two parents)")
        seen.add(index)
        world = parent @ _node_matrix(doc, node, f"nodes[{index}]")
        if not np.isfinite(world).all():
            raise MeshError(f"glTF nodes[{index}]: the product of the node transforms overflows")
        if "mesh" in node:
            out.append((node["mesh"], world))
        children = node.get("children", [])
        if not isinstance(children, list):
            raise MeshError(f"glTF nodes[{index}]: children is not a list")
        stack.extend((c, world) for c in reversed(children))
    return out


def _material(doc: _Document, index):
    """(Material, texCoord set of its base-colour texture or None)."""
    mat = doc.item("materials", index)
    where = f"materials[{index}]"
    name = doc.field(mat, "name", str, "", where=where) or f"material {index}"
    pbr = doc.field(mat, "pbrMetallicRoughness", dict, {}, where=where)
    factor = pbr.get("baseColorFactor", [1.0, 1.0, 1.0, 1.0])
    if not isinstance(factor, list) or len(factor) != 4 or not all(_is(x, float) for x in factor):
        raise MeshError(f"glTF {where}: baseColorFactor needs 4 numbers")
    texture, source, tex_coord = None, None, None
    info = doc.field(pbr, "baseColorTexture", dict, where=where)
    if info is not None:
        tex = doc.item("textures", doc.field(info, "index", int, where=where + ".baseColorTexture"))
        tex_coord = doc.field(info, "texCoord", int, 0, where=where + ".baseColorTexture")
        if "source" in tex:
            texture, source = doc.image(tex["source"], f"glTF material '{name}'")
        else:
            warnings.warn(f"glTF material '{name}': its texture has no PNG/JPEG source (an extension's image "
                          "format?); loading without it", MeshWarning, stacklevel=2)
    return as_material(name, factor, texture=texture, texture_source=source if texture is not None else None), tex_coord


def _check_extensions(doc: _Document) -> None:
    required = doc.doc.get("extensionsRequired", [])
    if not isinstance(required, list):
        raise MeshError("glTF 'extensionsRequired' is not a list")
    required = [str(e) for e in required]
    compressed = [e for e in required if e in COMPRESSION]
    if compressed:
        raise MeshError(f"the glTF file is compressed with {', '.join(map(str, compressed))}, which is not supported; "
                        "decompress it first (e.g. gltf-transform copy in.glb out.glb)")
    unknown = [e for e in required if e not in HARMLESS]
    if unknown:
        raise MeshError(f"the glTF file requires the extension(s) {', '.join(unknown)}, which are not supported")


def read_gltf(data: bytes, base_dir: Path | None = None, binary_container: bool | None = None) -> dict:
    """Parse a ``.gltf`` (JSON) or ``.glb`` file's bytes into the arrays of
    :func:`~meshlab_vis.mesh.as_mesh`; buffers and images named by file are looked up
    under ``base_dir`` (None: only embedded data is read)."""
    binary = None
    if binary_container or (binary_container is None and data[:4] == b"glTF"):
        js, binary = split_glb(data)
    else:
        js = data
    try:
        parsed = json.loads(js.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise MeshError("the glTF JSON is not UTF-8 text") from None
    except (ValueError, RecursionError) as exc:
        raise MeshError(f"the glTF JSON is malformed ({str(exc)[:200]})") from None
    doc = _Document(parsed, binary, base_dir, len(data))
    asset = doc.field(doc.doc, "asset", dict, {}, where="document")
    version = str(asset.get("version", "2.0"))
    if not version.startswith("2"):
        raise MeshError(f"glTF version {version}; only glTF 2.0 is supported")
    _check_extensions(doc)
    return _assemble(doc)


def _assemble(doc: _Document) -> dict:
    instances = _instances(doc)
    plans, skipped = [], {}
    for mesh_index, world in instances:
        mesh = doc.item("meshes", mesh_index)
        prims = mesh.get("primitives", [])
        if not isinstance(prims, list):
            raise MeshError(f"glTF meshes[{mesh_index}]: primitives is not a list")
        for p, prim in enumerate(prims):
            where = f"meshes[{mesh_index}].primitives[{p}]"
            if not isinstance(prim, dict):
                raise MeshError(f"glTF {where} is not an object")
            ext = prim.get("extensions") or {}
            if isinstance(ext, dict) and any(e in ext for e in COMPRESSION):
                raise MeshError(f"glTF {where} is Draco/meshopt compressed ({', '.join(e for e in COMPRESSION if e in ext)}), "
                                "which is not supported; decompress it first")
            mode = doc.field(prim, "mode", int, 4, where=where)
            if mode not in (4, 5, 6):
                skipped[MODES.get(mode, f"mode {mode}")] = skipped.get(MODES.get(mode, f"mode {mode}"), 0) + 1
                continue
            attrs = doc.field(prim, "attributes", dict, {}, where=where)
            if "POSITION" not in attrs:
                raise MeshError(f"glTF {where} has no POSITION attribute")
            plans.append((where, prim, attrs, mode, world))
    if not plans:
        found = ", ".join(f"{n} {k}" for k, n in skipped.items()) or "no primitives"
        raise MeshError(f"contains no triangles (the glTF default scene has {found}); a triangle mesh is needed")
    if skipped:
        warnings.warn("glTF: left out " + ", ".join(f"{n} {k} primitive(s)" for k, n in skipped.items())
                      + " (only triangles are read)", MeshWarning, stacklevel=3)
    total = 0
    for where, prim, attrs, mode, _ in plans:
        source = prim.get("indices", attrs["POSITION"])
        total += doc.field(doc.item("accessors", source), "count", int, 0, where=where)
    if total > 3 * MAX_FACES:
        raise MeshError(f"the glTF scene has {total // 3:,} triangles or more, above the supported {MAX_FACES:,}")

    materials, mat_of, mat_coord = [], {}, {}
    Vs, Fs, Ns, Cs, UVs, FUVs, FMs = [], [], [], [], [], [], []
    offset = uv_offset = 0
    for where, prim, attrs, mode, world in plans:
        V = doc.accessor(attrs["POSITION"]).astype(np.float64)
        if V.shape[1] != 3:
            raise MeshError(f"glTF {where}: POSITION must be VEC3")
        n = V.shape[0]
        if "indices" in prim:
            idx = doc.accessor(prim["indices"], normalize=False)
            if idx.shape[1] != 1 or idx.dtype.kind != "u":
                raise MeshError(f"glTF {where}: indices must be unsigned integer scalars")
            idx = idx.ravel().astype(np.int64)
        else:
            idx = np.arange(n, dtype=np.int64)
        if idx.size and int(idx.max()) >= n:
            raise MeshError(f"glTF {where}: index {int(idx.max())} outside its {n} vertices")
        if mode == 4:
            F = idx[: idx.size - idx.size % 3].reshape(-1, 3)
        elif mode == 5:
            F = strip_triangles(idx)
        else:
            F = idx[fan_triangles(np.array([idx.size]))] if idx.size >= 3 else np.zeros((0, 3), np.int64)
        linear = world[:3, :3]
        Vw = V @ linear.T + world[:3, 3]
        if np.linalg.det(linear) < 0:  # a mirroring transform turns the faces inside out
            F = F[:, [0, 2, 1]]
        Vs.append(Vw)
        Fs.append(F + offset)
        if "NORMAL" in attrs:
            N = doc.accessor(attrs["NORMAL"]).astype(np.float64)
            if N.shape != (n, 3):
                raise MeshError(f"glTF {where}: NORMAL must be VEC3 with one per vertex")
            with np.errstate(all="ignore"):
                N = N @ np.linalg.pinv(linear)  # the inverse transpose, applied to row vectors
                N = N / np.linalg.norm(N, axis=1, keepdims=True)
            Ns.append(np.where(np.isfinite(N), N, 0.0))
        else:
            Ns.append(None)
        Cs.append(_color(doc, attrs, n, where))
        key = doc.field(prim, "material", int, -1, where=where)
        if key not in mat_of:
            if key == -1:
                mat, coord = as_material("default"), None
            else:
                mat, coord = _material(doc, key)
            mat_of[key] = len(materials)
            mat_coord[key] = coord
            materials.append(mat)
        coord = mat_coord[key]
        uv_name = f"TEXCOORD_{coord}" if coord is not None else "TEXCOORD_0"
        if uv_name in attrs:
            uv = doc.accessor(attrs[uv_name]).astype(np.float64)
            if uv.shape != (n, 2):
                raise MeshError(f"glTF {where}: {uv_name} must be VEC2 with one per vertex")
            uv[:, 1] = 1.0 - uv[:, 1]  # glTF's texture origin is the top left
            UVs.append(uv)
            FUVs.append(F + uv_offset)
            uv_offset += n
        else:
            UVs.append(None)
            FUVs.append(F)
        FMs.append(np.full(F.shape[0], mat_of[key], np.int32))
        offset += n
    return _combine(Vs, Fs, Ns, Cs, UVs, FUVs, FMs, materials)


def _color(doc: _Document, attrs: dict, n: int, where: str):
    if "COLOR_0" not in attrs:
        return None
    c = doc.accessor(attrs["COLOR_0"])
    if c.shape[0] != n or c.shape[1] not in (3, 4) or c.dtype.kind in "iu":
        raise MeshError(f"glTF {where}: COLOR_0 must be float or normalized VEC3/VEC4, one per vertex")
    c = np.asarray(c, np.float64)
    if not np.isfinite(c).all():
        raise MeshError(f"glTF {where}: COLOR_0 holds NaN or infinite values")
    rgb = linear_to_srgb(np.asarray(c[:, :3], np.float64))  # glTF vertex colours are linear; the Mesh stores sRGB
    alpha = np.clip(c[:, 3:4], 0.0, 1.0) if c.shape[1] == 4 else np.ones((n, 1))
    return np.concatenate([rgb, alpha], axis=1)


def _combine(Vs, Fs, Ns, Cs, UVs, FUVs, FMs, materials) -> dict:
    out = {"V": np.concatenate(Vs), "F": np.concatenate(Fs)}
    if all(N is not None for N in Ns):
        out["N"] = np.concatenate(Ns)
    if any(c is not None for c in Cs):
        out["colors"] = np.concatenate([c if c is not None else np.ones((v.shape[0], 4)) for c, v in zip(Cs, Vs)])
    if any(uv is not None for uv in UVs):
        spare = sum(uv.shape[0] for uv in UVs if uv is not None)  # an appended (0, 0) for the rest
        out["UV"] = np.concatenate([uv for uv in UVs if uv is not None] + [np.zeros((1, 2))])
        out["FUV"] = np.concatenate([f if uv is not None else np.full_like(f, spare) for f, uv in zip(FUVs, UVs)])
    if len(materials) > 1 or materials[0].name != "default":
        out["materials"], out["face_material"] = materials, np.concatenate(FMs)
    return out
