"""STL (binary and ASCII): a triangle soup, three vertices per facet.

The facet normals are not kept (the pipeline computes its own); :func:`read_stl` returns
the soup, which :func:`meshlab_vis.io.read.load_mesh` welds by exact position.
"""

from __future__ import annotations

import re
from itertools import chain

import numpy as np

from meshlab_vis.errors import MeshError

HEADER_BYTES = 84
FACET_BYTES = 50
_FACET = np.dtype([("normal", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])
_VERTEX = re.compile(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)")


def read_stl(data: bytes) -> dict:
    """Parse an STL file's bytes into ``V (3m, 3)`` float64 and ``F (m, 3)``.

    A file is binary when its size is exactly 84 + 50 x the triangle count in its header
    (binary files may also start with "solid"), ASCII when it starts with "solid".
    """
    if len(data) >= HEADER_BYTES:
        count = int.from_bytes(data[80:84], "little")
        if len(data) == HEADER_BYTES + FACET_BYTES * count:
            return _binary(data, count)
    if data.lstrip()[:5].lower() == b"solid":
        return _ascii(data)
    if len(data) < HEADER_BYTES:
        raise MeshError(f"truncated binary STL ({len(data)} bytes, the header alone is {HEADER_BYTES})")
    count = int.from_bytes(data[80:84], "little")
    raise MeshError(
        f"binary STL declares {count:,} triangles ({HEADER_BYTES + FACET_BYTES * count:,} bytes) "
        f"but the file has {len(data):,} bytes; it is truncated or not an STL file"
    )


def _binary(data: bytes, count: int) -> dict:
    if count == 0:
        raise MeshError("the STL file declares 0 triangles; it contains no triangles")
    facets = np.frombuffer(data, dtype=_FACET, count=count, offset=HEADER_BYTES)
    V = facets["v"].reshape(-1, 3).astype(np.float64)
    return {"V": V, "F": np.arange(3 * count, dtype=np.int64).reshape(-1, 3)}


def _ascii(data: bytes) -> dict:
    coords = _VERTEX.findall(data)
    if not coords:
        raise MeshError("ASCII STL without 'vertex' lines: it contains no triangles")
    if len(coords) % 3:
        raise MeshError(f"ASCII STL has {len(coords):,} vertices, not three per facet; the file is truncated or corrupt")
    try:
        V = np.fromiter(map(float, chain.from_iterable(coords)), np.float64, 3 * len(coords)).reshape(-1, 3)
    except ValueError:
        bad = next(c for c in coords if not _is_float_triple(c))
        raise MeshError(f"ASCII STL vertex {b' '.join(bad).decode('ascii', 'replace')!r} is not three numbers") from None
    return {"V": V, "F": np.arange(len(coords), dtype=np.int64).reshape(-1, 3)}


def _is_float_triple(triple) -> bool:
    try:
        [float(t) for t in triple]
    except ValueError:
        return False
    return True
