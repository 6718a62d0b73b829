"""Batched ray casting against a triangle mesh (Embree through ``embreex``).

Embree builds a BVH over millions of triangles in seconds and traces coherent rays at
millions per second per core. ``embreex`` releases the GIL inside ``run``, so rays are
split into chunks traced on a thread pool (all cores). Keep rays in a coherent order
(texel order, pixel order): it is worth several times the throughput.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

#: Rays per chunk handed to one thread (large enough to amortize the call, small enough
#: to balance the threads).
CHUNK = 1 << 17


def n_threads() -> int:
    return max(1, os.cpu_count() or 1)


def _prepare(origins, directions, tfar):
    """float32 contiguous origins, directions (k, 3) and ray lengths (k,)."""
    o = np.ascontiguousarray(origins, dtype=np.float32)
    d = np.ascontiguousarray(directions, dtype=np.float32)
    k = o.shape[0]
    if tfar is None:
        dist = np.full(k, 1e37, np.float32)
    else:
        dist = np.ascontiguousarray(np.broadcast_to(np.asarray(tfar, np.float32), (k,)))
    return o, d, dist


@dataclass(frozen=True)
class Hits:
    """Ray hits: ``t`` (k,) float32 distance (inf on miss), ``face`` (k,) int64 (-1 on
    miss) and barycentrics ``u``, ``v`` (k,) float32 of the hit in its face, such that the
    hit point is ``(1 - u - v) V[F[f, 0]] + u V[F[f, 1]] + v V[F[f, 2]]``."""

    t: np.ndarray
    face: np.ndarray
    u: np.ndarray
    v: np.ndarray

    @property
    def hit(self) -> np.ndarray:
        return self.face >= 0


class RayScene:
    """An acceleration structure over one triangle mesh.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    """

    def __init__(self, V: np.ndarray, F: np.ndarray):
        from embreex import mesh_construction, rtcore_scene

        self.n_faces = int(F.shape[0])
        self._scene = rtcore_scene.EmbreeScene()
        self._vertices = np.ascontiguousarray(V, dtype=np.float32)
        self._indices = np.ascontiguousarray(F, dtype=np.int32)
        mesh_construction.TriangleMesh(self._scene, self._vertices, self._indices)
        # Embree builds lazily on the first query: force the build now so that timings
        # of "build" and "trace" are separate and honest.
        self._scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
        self.rays_cast = 0
        self._count_lock = threading.Lock()

    def _chunks(self, k: int):
        return [(s, min(s + CHUNK, k)) for s in range(0, k, CHUNK)]

    def intersect(self, origins: np.ndarray, directions: np.ndarray, tfar: np.ndarray | float | None = None) -> Hits:
        """Nearest hit along each ray within ``[0, tfar]``, traced on all cores.

        origins, directions : (k, 3) float; directions need not be unit (t is then in
        units of the direction's length). tfar : (k,) float, scalar or None (infinite).
        """
        o, d, dist = _prepare(origins, directions, tfar)
        k = o.shape[0]
        t = np.empty(k, np.float32)
        face = np.empty(k, np.int64)
        u = np.empty(k, np.float32)
        v = np.empty(k, np.float32)

        def work(span):
            a, b = span
            t[a:b], face[a:b], u[a:b], v[a:b] = self._trace(o[a:b], d[a:b], dist[a:b])

        self._run(work, k)
        return Hits(t=t, face=face, u=u, v=v)

    def intersect_serial(self, origins: np.ndarray, directions: np.ndarray, tfar=None) -> Hits:
        """:meth:`intersect` on the calling thread only (for callers that already run a
        thread pool); counts its rays."""
        o, d, dist = _prepare(origins, directions, tfar)
        self._count(o.shape[0])
        return Hits(*self._trace(o, d, dist))

    def _trace(self, o, d, dist):
        r = self._scene.run(o, d, dists=dist.copy(), output=1)
        prim = r["primID"]
        return np.where(prim >= 0, r["tfar"], np.inf).astype(np.float32), prim.astype(np.int64), r["u"], r["v"]

    def occluded(self, origins: np.ndarray, directions: np.ndarray, tfar: np.ndarray | float | None = None) -> np.ndarray:
        """Whether anything is hit within ``[0, tfar]`` along each ray, (k,) bool."""
        o, d, dist = _prepare(origins, directions, tfar)
        k = o.shape[0]
        out = np.empty(k, bool)

        def work(span):
            a, b = span
            out[a:b] = self._scene.run(o[a:b], d[a:b], dists=dist[a:b].copy(), query="OCCLUDED") >= 0

        self._run(work, k)
        return out

    def occluded_serial(self, origins: np.ndarray, directions: np.ndarray, tfar=None) -> np.ndarray:
        """:meth:`occluded` on the calling thread only; counts its rays."""
        o, d, dist = _prepare(origins, directions, tfar)
        self._count(o.shape[0])
        return self._scene.run(o, d, dists=dist.copy(), query="OCCLUDED") >= 0

    def _count(self, k: int) -> None:
        with self._count_lock:  # worker threads count concurrently
            self.rays_cast += k

    def _run(self, work, k: int) -> None:
        spans = self._chunks(k)
        self._count(k)
        if len(spans) <= 1 or n_threads() == 1:
            for span in spans:
                work(span)
            return
        with ThreadPoolExecutor(n_threads()) as pool:
            list(pool.map(work, spans))
