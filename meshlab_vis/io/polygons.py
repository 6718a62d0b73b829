"""Polygons and triangle strips to triangles (vectorized), shared by the text and binary
readers."""

from __future__ import annotations

import numpy as np

from meshlab_vis.errors import MeshError


def fan_triangles(counts: np.ndarray) -> np.ndarray:
    """Fan triangulation of polygons stored flat, corner after corner.

    Parameters
    ----------
    counts : (p,) int
        Corners of each polygon (each >= 3).

    Returns
    -------
    (m, 3) int64
        Indices into the flat corner array: polygon ``k`` with first corner ``s`` gives
        triangles ``(s, s+i, s+i+1)`` for ``i = 1 .. counts[k] - 2``.
    """
    counts = np.asarray(counts, np.int64)
    if counts.size == 0:
        return np.zeros((0, 3), np.int64)
    if counts.min() < 3:
        bad = int(np.argmax(counts < 3))
        raise MeshError(f"polygon {bad} has {int(counts[bad])} corners; a face needs at least 3")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    per = counts - 2
    first = np.repeat(starts, per)
    # i runs 1 .. counts-2 inside each polygon.
    i = np.arange(int(per.sum()), dtype=np.int64) - np.repeat(np.cumsum(per) - per, per) + 1
    return np.stack([first, first + i, first + i + 1], axis=1)


def strip_triangles(indices: np.ndarray) -> np.ndarray:
    """Triangles of triangle strips stored flat, ``-1`` separating strips.

    Every third consecutive index of a strip makes a triangle; every second triangle of a
    strip has its winding swapped so all face the same way. Triangles that repeat a
    vertex (the degenerate joints strippers insert between strips) are dropped.

    Parameters
    ----------
    indices : (k,) int
        Strip vertex indices, ``-1`` restarts a strip.

    Returns
    -------
    (m, 3) int64
    """
    a = np.asarray(indices, np.int64).ravel()
    if a.size < 3:
        return np.zeros((0, 3), np.int64)
    restart = a < 0
    pos = np.arange(a.size)
    # Start of the strip each index belongs to: just after the last restart before it.
    last_restart = np.maximum.accumulate(np.where(restart, pos, -1))
    start = last_restart + 1
    i = pos[:-2]
    ok = ~(restart[:-2] | restart[1:-1] | restart[2:])
    i = i[ok]
    odd = ((i - start[i]) % 2).astype(bool)
    tri = np.stack([a[i], a[i + 1], a[i + 2]], axis=1)
    tri[odd] = tri[odd][:, [1, 0, 2]]
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 2] != tri[:, 0])
    return tri[keep]
