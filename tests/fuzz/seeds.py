"""The seed corpus of each reader's fuzzing: small valid files that reach each feature
(colours, strips, materials, textures, transforms, sparse accessors ...) and the hostile
files of the command test."""

from __future__ import annotations

import io
import struct
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io"))
from gltf_builder import Builder, triangle_primitive  # noqa: E402
from hostile_files import hostile_files  # noqa: E402

READERS = ("obj", "mtl", "ply", "stl", "off", "gltf", "glb", "npz")

QUAD = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)


def _ply(text: bool, order: str = "<") -> bytes:
    fmt = "ascii" if text else {"<": "binary_little_endian", ">": "binary_big_endian"}[order]
    head = (f"ply\nformat {fmt} 1.0\ncomment TextureFile t.png\nelement vertex 4\nproperty float x\n"
            "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
            "property float s\nproperty float t\nelement face 2\nproperty list uchar int vertex_indices\n"
            "element tristrips 1\nproperty list int int vertex_indices\nend_header\n")
    if text:
        body = "".join(f"{x} {y} {z} 255 128 0 {x} {y}\n" for x, y, z in QUAD)
        body += "3 0 1 2\n4 0 1 2 3\n6 0 1 2 -1 1 3\n"
        return (head + body).encode()
    vert = np.zeros(4, [("p", f"{order}f4", 3), ("c", "u1", 3), ("uv", f"{order}f4", 2)])
    vert["p"], vert["c"], vert["uv"] = QUAD, [255, 128, 0], QUAD[:, :2]
    faces = b"\x03" + np.array([0, 1, 2], f"{order}i4").tobytes() + b"\x04" + np.arange(4, dtype=f"{order}i4").tobytes()
    strips = np.array([6, 0, 1, 2, -1, 1, 3], f"{order}i4").tobytes()
    return head.encode() + vert.tobytes() + faces + strips


def _glb() -> bytes:
    b = Builder()
    tex = b.image(np.array([[[255, 0, 0], [0, 255, 0]]], np.uint8))
    mat = b.material((0.5, 1, 1, 1), tex, tex_coord=1)
    prim = triangle_primitive(b, QUAD, [[0, 1, 2], [0, 2, 3]], TEXCOORD_1=(QUAD[:, :2].copy(), False),
                              COLOR_0=(np.full((4, 4), 200, np.uint8), True))
    prim["material"] = mat
    strip = {"attributes": {"POSITION": b.accessor(QUAD + np.float32(1))}, "mode": 5}
    b.mesh([prim, strip])
    child = b.node(root=False, mesh=0, translation=[1, 0, 0])
    b.node(children=[child], rotation=[0, 0, 0.7071, 0.7071], scale=[2, 2, 2])
    return b.glb()


def _gltf() -> bytes:
    b = Builder()
    pos = b.accessor(QUAD, stride=16)
    sparse_idx = b.view(np.array([1], np.uint16).tobytes())
    sparse_val = b.view(np.array([[5, 0, 0]], np.float32).tobytes())
    b.doc["accessors"][pos]["sparse"] = {"count": 1, "indices": {"bufferView": sparse_idx, "componentType": 5123},
                                         "values": {"bufferView": sparse_val}}
    normals = b.accessor(np.tile(np.array([0, 0, 1], np.float32), (4, 1)))
    b.mesh([{"attributes": {"POSITION": pos, "NORMAL": normals}, "indices": b.accessor(np.arange(4, dtype=np.uint8)),
             "mode": 6, "material": b.material((1, 0, 0, 1))}])
    b.node(mesh=0, matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1])
    return b.gltf()[0].encode()


def _npz() -> bytes:
    from meshlab_vis.io.npz import save_npz
    from meshlab_vis.mesh import as_material, as_mesh

    mesh = as_mesh(QUAD, [[0, 1, 2], [0, 2, 3]], UV=QUAD[:, :2], FUV=[[0, 1, 2], [0, 2, 3]],
                   colors=np.full((4, 3), 0.5), materials=[as_material("a", texture=np.zeros((1, 2, 4), np.uint8))],
                   face_material=[0, 0])
    buf = io.BytesIO()
    save_npz(mesh, buf)
    return buf.getvalue()


def seeds(reader: str) -> dict[str, bytes]:
    """Seed name -> bytes for ``reader`` (one of :data:`READERS`)."""
    if reader == "obj":
        out = {"colours.obj": b"mtllib m.mtl\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
                              b"vt 1 1\nvn 0 0 1\nusemtl a\nf 1/1/1 2/2/1 3/3/1 4/1/1\nusemtl b\nf -4//1 -3//1 -1//1\n"
                              b"f 1/1 2/2 3/3\nl 1 2\n# comment\ng group\ns off\n"}
    elif reader == "mtl":
        out = {"m.mtl": b"# exporter\nnewmtl a\nKd 1 0 0.5\nd 0.5\nTr 0.2\nmap_Kd -s 1 1 1 -o 0 0 -bm 0.3 my tex.png\n"
                        b"newmtl b\nKd 0.5\nmap_Kd -clamp on t.png\nKd spectral x.rfl\n"}
    elif reader == "ply":
        out = {"ascii.ply": _ply(True), "le.ply": _ply(False, "<"), "be.ply": _ply(False, ">")}
    elif reader == "stl":
        tri = QUAD[[0, 1, 2, 0, 2, 3]]
        facets = b"".join(b"\0" * 12 + tri[3 * i:3 * i + 3].tobytes() + b"\0\0" for i in range(2))
        out = {"binary.stl": b"solid binary".ljust(80) + struct.pack("<I", 2) + facets,
               "ascii.stl": b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                            b"endloop\nendfacet\nendsolid t\n"}
    elif reader == "off":
        out = {"c.off": b"COFF\n# c\n4 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 1 1 1\n4 0 1 2 3\n"
                        b"3 0 2 3 1 0 0\n",
               "n.off": b"NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"}
    elif reader == "gltf":
        out = {"sparse.gltf": _gltf()}
    elif reader == "glb":
        out = {"two.glb": _glb()}
    elif reader == "npz":
        out = {"m.npz": _npz()}
    else:
        raise ValueError(f"unknown reader {reader!r}; one of {', '.join(READERS)}")
    suffix = "." + {"mtl": "obj"}.get(reader, reader)
    out.update({k: v for k, v in hostile_files().items() if k.endswith(suffix) and reader != "mtl"})
    return out


def write_seeds(reader: str, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in seeds(reader).items():
        (folder / name).write_bytes(data)
    return folder
