"""Hostile mesh files: each must be refused with a one-line MeshError by every command.

Used by the command test (``tests/commands/test_hostile_inputs.py``) and as seeds of the
readers' fuzzing (``tests/fuzz``).
"""

from __future__ import annotations

import io
import json
import struct
import zipfile
from pathlib import Path

import numpy as np

TRI_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def _stl(V: np.ndarray, count: int | None = None) -> bytes:
    F = np.arange(len(V)).reshape(-1, 3)
    facets = b"".join(b"\0" * 12 + V[f].astype("<f4").tobytes() + b"\0\0" for f in F)
    return b"\0" * 80 + struct.pack("<I", len(F) if count is None else count) + facets


def _glb(doc: dict, binary: bytes) -> bytes:
    from meshlab_vis.io.gltf import pack_glb

    return pack_glb(doc, binary)


def _tri_glb(scale=(1, 1, 1), count=3) -> bytes:
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    doc = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "scene": 0,
           "nodes": [{"mesh": 0, "scale": list(scale)}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3"}],
           "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": [{"byteLength": 36}]}
    return _glb(doc, V.tobytes())


def _npz_declaring(shape) -> bytes:
    head = io.BytesIO()
    np.lib.format.write_array_header_1_0(head, {"descr": "<f8", "fortran_order": False, "shape": shape})
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        z.writestr("V.npy", head.getvalue() + b"\0" * 72)
        z.writestr("F.npy", head.getvalue())
    return out.getvalue()


def hostile_files() -> dict[str, bytes]:
    """File name -> contents; the name's suffix is its format."""
    ply_head = ("ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\n"
                "property float z\nelement face {m}\nproperty list uchar int vertex_indices\nend_header\n")
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    return {
        "near_max.obj": "v 1e308 1e308 -1e308\nv -1e308 1e308 1e308\nv 1e308 -1e308 1e308\nf 1 2 3\n".encode(),
        "float32_max.stl": _stl(np.array([[3e38, 0, 0], [0, 3e38, 0], [0, 0, -3e38]], np.float32)),
        "huge.ply": ply_head.format(n=3, m=1).encode() + np.array([[1e30, 0, 0], [0, 1e30, 0], [0, 0, 1e30]],
                                                                   "<f4").tobytes() + b"\x03" + np.arange(3, dtype="<i4").tobytes(),
        "overflow_scale.glb": _tri_glb(scale=(1e300, 1e300, 1e300)),
        "nan.obj": TRI_OBJ.replace("v 1 0 0", "v nan 0 0").encode(),
        "inf.off": b"OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n",
        "truncated.stl": _stl(tri)[:-7],
        "truncated.glb": _tri_glb()[:-10],
        "truncated.ply": (ply_head.format(n=3, m=1).encode() + tri.astype("<f4").tobytes())[:-5],
        "billions.ply": ply_head.format(n=3_000_000_000, m=6_000_000_000).encode() + b"\0" * 100,
        "billions.off": b"OFF\n2000000000 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "billions.stl": _stl(tri, count=1_500_000_000),
        "billions.glb": _tri_glb(count=2_000_000_000),
        "billions.npz": _npz_declaring((2_000_000_000, 3)),
        "index0.obj": TRI_OBJ.replace("f 1 2 3", "f 0 1 2").encode(),
        "bad_utf8.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\ng \xff\xfe\xfa\nf 1 2 3\n",
        "bad_utf8.gltf": b'{"asset": {"version": "2.0", "generator": "\xff\xfe"}}',
        "cycle.gltf": json.dumps({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
                                  "nodes": [{"children": [1]}, {"children": [0]}]}).encode(),
        "garbage.ply": b"ply\n\x00\x01\x02 this is not a header",
        "garbage.npz": b"PK\x03\x04 not really a zip archive",
    }


def write_hostile_files(folder: Path) -> dict[str, Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for name, data in hostile_files().items():
        (folder / name).write_bytes(data)
        out[name] = folder / name
    return out
