"""A small glTF document builder for the reader's tests (arrays in, .glb / .gltf out)."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
from PIL import Image

from meshlab_vis.io.gltf import pack_glb

CTYPE = {np.dtype(np.int8): 5120, np.dtype(np.uint8): 5121, np.dtype(np.int16): 5122,
         np.dtype(np.uint16): 5123, np.dtype(np.uint32): 5125, np.dtype(np.float32): 5126}
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}


class Builder:
    def __init__(self):
        self.blob = io.BytesIO()
        self.doc = {"asset": {"version": "2.0"}, "buffers": [], "bufferViews": [], "accessors": [],
                    "meshes": [], "nodes": [], "scenes": [{"nodes": []}], "scene": 0}

    def view(self, data: bytes, stride=None) -> int:
        self.blob.write(b"\0" * (-self.blob.tell() % 4))
        view = {"buffer": 0, "byteOffset": self.blob.tell(), "byteLength": len(data)}
        if stride:
            view["byteStride"] = stride
        self.blob.write(data)
        self.doc["bufferViews"].append(view)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, array, normalized=False, stride=None) -> int:
        a = np.ascontiguousarray(array)
        width = 1 if a.ndim == 1 else a.shape[1]
        raw = a.tobytes()
        if stride:  # interleave with padding
            elem = a.dtype.itemsize * width
            rows = [raw[i * elem:(i + 1) * elem] + b"\xee" * (stride - elem) for i in range(len(a))]
            raw = b"".join(rows)
        acc = {"bufferView": self.view(raw, stride), "componentType": CTYPE[a.dtype], "count": len(a),
               "type": TYPES[width]}
        if normalized:
            acc["normalized"] = True
        if a.dtype == np.float32 and width == 3:
            acc["min"], acc["max"] = a.min(0).tolist(), a.max(0).tolist()
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def image(self, rgb: np.ndarray, name="tex") -> int:
        png = io.BytesIO()
        Image.fromarray(rgb).save(png, format="PNG")
        self.doc.setdefault("images", []).append({"bufferView": self.view(png.getvalue()), "mimeType": "image/png",
                                                  "name": name})
        self.doc.setdefault("textures", []).append({"source": len(self.doc["images"]) - 1})
        return len(self.doc["textures"]) - 1

    def material(self, factor=(1, 1, 1, 1), texture=None, tex_coord=0) -> int:
        pbr = {"baseColorFactor": list(factor)}
        if texture is not None:
            pbr["baseColorTexture"] = {"index": texture, "texCoord": tex_coord}
        self.doc.setdefault("materials", []).append({"name": f"m{len(self.doc.get('materials', []))}",
                                                     "pbrMetallicRoughness": pbr})
        return len(self.doc["materials"]) - 1

    def mesh(self, primitives: list[dict]) -> int:
        self.doc["meshes"].append({"primitives": primitives})
        return len(self.doc["meshes"]) - 1

    def node(self, root=True, **fields) -> int:
        self.doc["nodes"].append(fields)
        index = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(index)
        return index

    def glb(self) -> bytes:
        self.doc["buffers"] = [{"byteLength": self.blob.tell()}]
        return pack_glb(self.doc, self.blob.getvalue())

    def gltf(self, bin_name=None) -> tuple[str, bytes]:
        """The JSON text and the buffer (a data URI when ``bin_name`` is None)."""
        data = self.blob.getvalue()
        uri = bin_name if bin_name else "data:application/octet-stream;base64," + base64.b64encode(data).decode()
        self.doc["buffers"] = [{"byteLength": len(data), "uri": uri}]
        return json.dumps(self.doc), data


def triangle_primitive(b: Builder, V, F, **attributes) -> dict:
    prim = {"attributes": {"POSITION": b.accessor(np.asarray(V, np.float32))},
            "indices": b.accessor(np.asarray(F, np.uint16).ravel())}
    for name, (array, normalized) in attributes.items():
        prim["attributes"][name] = b.accessor(array, normalized=normalized)
    return prim


