"""Batched ray casting against a triangle mesh (Embree through ``embreex``).

Embree builds a BVH over millions of triangles in seconds and traces coherent rays at
millions per second per core. Where the scene's Embree handle is known (``handle``),
compiled kernels (``ray_kernels.trace_rays``, ``ray_kernels.nearest_along``) call Embree's
rtcIntersect1 directly, without per-call arrays and with the GIL released; otherwise
``embreex``'s ``run`` traces (it releases the GIL too). Rays are split into chunks
traced on a thread pool (all cores). Keep rays in a coherent order (texel tiles, pixel
order): it is worth several times the throughput.
"""

from __future__ import annotations

import ctypes
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from meshlab_vis.geometry import ray_kernels

#: Rays per chunk handed to one thread (large enough to amortize the call, small enough
#: to balance the threads).
CHUNK = 1 << 17


def n_threads() -> int:
    """Threads the native work of this process may use (the ray batches, the bake's
    passes): ``$NUMBA_NUM_THREADS`` when set (a batch worker's ``--native-threads``,
    which holds numba's loops to the same count), else the core count."""
    wanted = os.environ.get("NUMBA_NUM_THREADS", "")
    return int(wanted) if wanted.isdigit() and int(wanted) >= 1 else max(1, os.cpu_count() or 1)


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

    The BVH is built on a background thread (Embree's build runs on all cores with the
    GIL released), so the caller can do other work meanwhile; every query waits for it.
    ``build_s`` is the build's duration, ``wait()`` blocks until it is done.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    """

    def __init__(self, V: np.ndarray, F: np.ndarray):
        from embreex import rtcore, rtcore_scene

        self.n_faces = int(F.shape[0])
        device = rtcore.EmbreeDevice()
        self._scene = rtcore_scene.EmbreeScene(device)  # robust mode: watertight at edges
        self._device = device
        self.rays_cast = 0
        self._count_lock = threading.Lock()
        self.build_s = 0.0
        native = _native_handles(self._scene, device)
        #: Whether Embree reads the arrays in place (else embreex copied them).
        self.shared = native is not None
        #: Embree's scene handle, which the compiled kernels trace directly (no
        #: per-call arrays, one pass per batch); None where embreex's object layout is
        #: not the one checked for (then rays go through embreex's ``run``).
        self.handle = native.scene if native is not None else None
        if native is None:
            self._keep = _attach_copied(self._scene, V, F)
            self._build = None
            self._commit_by_query()
        else:
            self._keep = _attach_shared(native, V, F)
            self._build = threading.Thread(target=self._commit_native, args=(native,), daemon=True)
            self._build.start()

    def _commit_native(self, native) -> None:
        start = time.perf_counter()
        native.lib.rtcCommitScene(native.scene)  # ctypes releases the GIL
        self._scene.is_committed = 1
        self.build_s = time.perf_counter() - start

    def _commit_by_query(self) -> None:
        # embreex builds lazily on the first query (holding the GIL).
        start = time.perf_counter()
        self._scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
        self.build_s = time.perf_counter() - start

    def wait(self) -> None:
        """Block until the BVH is built."""
        build = self._build
        if build is not None:
            build.join()

    def _chunks(self, k: int):
        return [(s, min(s + CHUNK, k)) for s in range(0, k, CHUNK)]

    def intersect(self, origins: np.ndarray, directions: np.ndarray, tfar: np.ndarray | float | None = None) -> Hits:
        """Nearest hit along each ray within ``[0, tfar]``, traced on all cores.

        origins, directions : (k, 3) float; directions need not be unit (t is then in
        units of the direction's length). tfar : (k,) float, scalar or None (infinite).
        """
        o, d, dist = _prepare(origins, directions, tfar)
        self.wait()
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
        self.wait()
        self.count(o.shape[0])
        return Hits(*self._trace(o, d, dist))

    def _trace(self, o, d, dist):
        if self.handle is not None:
            k = o.shape[0]
            t, face, u, v = np.empty(k, np.float32), np.empty(k, np.int64), np.empty(k, np.float32), np.empty(k, np.float32)
            ray_kernels.trace_rays(self.handle, o, d, dist, t, face, u, v)
            return t, face, u, v
        r = self._scene.run(o, d, dists=dist.copy(), output=1)
        prim, t = r["primID"], r["tfar"]
        t[prim < 0] = np.inf
        return t, prim.astype(np.int64), r["u"], r["v"]

    def occluded(self, origins: np.ndarray, directions: np.ndarray, tfar: np.ndarray | float | None = None) -> np.ndarray:
        """Whether anything is hit within ``[0, tfar]`` along each ray, (k,) bool."""
        o, d, dist = _prepare(origins, directions, tfar)
        self.wait()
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
        self.wait()
        self.count(o.shape[0])
        return self._scene.run(o, d, dists=dist.copy(), query="OCCLUDED") >= 0

    def count(self, k: int) -> None:
        """Add ``k`` to ``rays_cast`` (also for kernels that trace ``handle`` themselves)."""
        with self._count_lock:  # worker threads count concurrently
            self.rays_cast += k

    def _run(self, work, k: int) -> None:
        spans = self._chunks(k)
        self.count(k)
        if len(spans) <= 1 or n_threads() == 1:
            for span in spans:
                work(span)
            return
        with ThreadPoolExecutor(n_threads()) as pool:
            list(pool.map(work, spans))


# Embree through ctypes, for the one step embreex does slowly: its TriangleMesh copies
# vertices and indices element by element through Python (~2.5 s for 3.6M triangles).
# Embree can instead read the numpy arrays in place (shared buffers). embreex keeps the
# scene handle in a C field; its position is checked against two fields whose values
# are known (the device object and the public ``is_committed``) before it is used, and
# anything unexpected falls back to embreex's own copy.
_RTC_GEOMETRY_TYPE_TRIANGLE = 0
_RTC_BUFFER_TYPE_INDEX = 0
_RTC_BUFFER_TYPE_VERTEX = 1
_RTC_FORMAT_UINT3 = 0x5003
_RTC_FORMAT_FLOAT3 = 0x9003


@dataclass(frozen=True)
class _Native:
    lib: ctypes.CDLL
    scene: int
    device: int


def _embree_library() -> ctypes.CDLL | None:
    """The Embree library embreex loaded (found among the process's mapped files)."""
    global _LIB
    if _LIB is not False:
        return _LIB
    _LIB = None
    try:
        with open("/proc/self/maps") as fh:
            paths = {line.split()[-1] for line in fh if "embree4" in line and line.rstrip().endswith((".so", ".4"))}
    except OSError:
        return None
    for path in sorted(paths):
        if "libembree4" not in os.path.basename(path):
            continue
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        vp = ctypes.c_void_p
        lib.rtcNewGeometry.restype = vp
        lib.rtcNewGeometry.argtypes = [vp, ctypes.c_int]
        lib.rtcSetSharedGeometryBuffer.argtypes = [vp, ctypes.c_int, ctypes.c_uint, ctypes.c_int, vp,
                                                   ctypes.c_size_t, ctypes.c_size_t, ctypes.c_size_t]
        lib.rtcCommitGeometry.argtypes = [vp]
        lib.rtcAttachGeometry.argtypes = [vp, vp]
        lib.rtcAttachGeometry.restype = ctypes.c_uint
        lib.rtcReleaseGeometry.argtypes = [vp]
        lib.rtcCommitScene.argtypes = [vp]
        lib.rtcGetSceneFlags.argtypes = [vp]
        lib.rtcGetSceneFlags.restype = ctypes.c_int
        # The compiled kernels call Embree by symbol name: make the library's symbols
        # visible to numba's JIT linker.
        import llvmlite.binding

        try:
            llvmlite.binding.load_library_permanently(path)
        except Exception:  # noqa: BLE001 - then rays go through embreex
            continue
        _LIB = lib
        break
    return _LIB


_LIB: ctypes.CDLL | None | bool = False


def _native_handles(scene, device) -> _Native | None:
    """Embree's scene and device handles behind embreex's objects, or None."""
    lib = _embree_library()
    if lib is None:
        return None
    ptr = ctypes.sizeof(ctypes.c_void_p)
    head = 2 * ptr  # PyObject_HEAD: reference count and type
    # EmbreeScene: RTCScene scene_i; int is_committed; EmbreeDevice device.
    if ctypes.c_void_p.from_address(id(scene) + head + 2 * ptr).value != id(device):
        return None
    flag = ctypes.c_int.from_address(id(scene) + head + ptr)
    if flag.value != 0:
        return None
    scene.is_committed = 7
    seen = flag.value
    scene.is_committed = 0
    if seen != 7:
        return None
    handle = ctypes.c_void_p.from_address(id(scene) + head).value
    if not handle:
        return None
    device_handle = ctypes.c_void_p.from_address(id(device) + head).value  # EmbreeDevice: RTCDevice device
    if not device_handle:
        return None
    return _Native(lib=lib, scene=handle, device=device_handle)


def _attach_shared(native: _Native, V: np.ndarray, F: np.ndarray):
    """Attach the triangles as shared buffers; returns the arrays Embree reads."""
    n = V.shape[0]
    # Embree reads vertices with 16-byte loads: one padding vertex at the end.
    vertices = np.zeros((n + 1, 3), np.float32)
    vertices[:n] = V
    indices = np.ascontiguousarray(F, dtype=np.uint32)
    lib = native.lib
    geom = lib.rtcNewGeometry(native.device, _RTC_GEOMETRY_TYPE_TRIANGLE)
    lib.rtcSetSharedGeometryBuffer(geom, _RTC_BUFFER_TYPE_VERTEX, 0, _RTC_FORMAT_FLOAT3, vertices.ctypes.data, 0, 12, n)
    lib.rtcSetSharedGeometryBuffer(geom, _RTC_BUFFER_TYPE_INDEX, 0, _RTC_FORMAT_UINT3, indices.ctypes.data, 0, 12,
                                   indices.shape[0])
    lib.rtcCommitGeometry(geom)
    lib.rtcAttachGeometry(native.scene, geom)
    lib.rtcReleaseGeometry(geom)
    return vertices, indices


def _attach_copied(scene, V: np.ndarray, F: np.ndarray):
    """embreex's own (copying) triangle mesh."""
    from embreex import mesh_construction

    vertices = np.ascontiguousarray(V, dtype=np.float32)
    indices = np.ascontiguousarray(F, dtype=np.int32)
    mesh_construction.TriangleMesh(scene, vertices, indices)
    return vertices, indices
