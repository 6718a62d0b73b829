"""Compiled ray kernels calling Embree's rtcIntersect1 directly (numba, cached on disk).

:class:`meshlab_vis.geometry.rays.RayScene` hands its Embree scene handle to these loops:
one call traces a whole batch without per-call arrays and with the GIL released, so
worker threads trace on all cores. :func:`trace_rays` is the nearest hit per ray;
:func:`nearest_along` the nearest surface along a line either way from a point, which
costs one ray where the side of that surface is guessed right; :func:`first_front` the
first hit on a face turned towards the ray (the cage rule of the baker). They are checked against
embreex's own tracing in the tests.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types

# Embree's single-ray query, called from compiled code by symbol name (``rays`` makes
# the library's symbols visible to the JIT linker before any of these kernels loads):
# rtcIntersect1(RTCScene scene, RTCRayHit* rayhit, RTCIntersectArguments* args).
_rtc_intersect1 = types.ExternalFunction("rtcIntersect1", types.void(types.uintp, types.voidptr, types.voidptr))
#: Float slots of one RTCRayHit (96 bytes, 16-byte aligned) plus alignment slack:
#: ray org xyz, tnear, dir xyz, time, tfar, mask, id, flags (0..11); hit Ng xyz, u, v,
#: primID, geomID, instID (12..19), instPrimID (20, Embree >= 4.3).
_RAYHIT_SLOTS = 24
_INVALID = 0xFFFFFFFF


@njit(cache=True, nogil=True, inline="always")
def _ray(scene, rh, ui, ox, oy, oz, dx, dy, dz, tfar):  # pragma: no cover - compiled
    """Trace one ray through Embree's rtcIntersect1 using the RTCRayHit ``rh`` (float32
    view) / ``ui`` (uint32 view of the same memory). Returns (t, face, u, v): t = inf
    and face = -1 on a miss."""
    return _ray_from(scene, rh, ui, ox, oy, oz, dx, dy, dz, np.float32(0.0), tfar)


@njit(cache=True, nogil=True, inline="always")
def _ray_from(scene, rh, ui, ox, oy, oz, dx, dy, dz, tnear, tfar):  # pragma: no cover - compiled
    """:func:`_ray` for the part [tnear, tfar] of the ray."""
    rh[0], rh[1], rh[2], rh[3] = ox, oy, oz, tnear
    rh[4], rh[5], rh[6], rh[7] = dx, dy, dz, 0.0
    rh[8] = tfar
    ui[9], ui[10], ui[11] = _INVALID, 0, 0
    ui[17], ui[18], ui[19] = _INVALID, _INVALID, _INVALID
    _rtc_intersect1(scene, rh.ctypes.data, 0)
    if ui[18] == _INVALID:
        return np.float32(np.inf), -1, np.float32(0.0), np.float32(0.0)
    return rh[8], np.int64(ui[17]), rh[15], rh[16]


@njit(cache=True, nogil=True)
def _rayhit():  # pragma: no cover - compiled
    """A 16-byte aligned RTCRayHit as float32 and uint32 views."""
    buf = np.zeros(_RAYHIT_SLOTS + 4, np.float32)
    at = ((16 - buf.ctypes.data % 16) % 16) // 4
    rh = buf[at:at + _RAYHIT_SLOTS]
    return rh, rh.view(np.uint32)


@njit(cache=True, nogil=True)
def trace_rays(scene, o, d, tfar, t, face, u, v):  # pragma: no cover - compiled
    """Nearest hit of each ray (o, d (k, 3) float32, tfar (k,) float32) in the Embree
    scene handle ``scene``: writes t (k,) float32 (inf on miss), face (k,) int64 (-1)
    and the hit's barycentrics u, v (k,) float32."""
    rh, ui = _rayhit()
    for i in range(o.shape[0]):
        t[i], face[i], u[i], v[i] = _ray(scene, rh, ui, o[i, 0], o[i, 1], o[i, 2], d[i, 0], d[i, 1], d[i, 2], tfar[i])


@njit(cache=True, nogil=True)
def nearest_along(scene, p, n, side, reach, face, u, v, dist):  # pragma: no cover - compiled
    """The nearest hit within ``reach`` of each point along +n or -n, mostly with one
    ray per point (the baker's one-ray-first search, in one pass, rays cast as needed).

    p, n (k, 3) float32 (n unit), side (k,) +-1 (s: the guessed side of the nearest
    surface), reach float32. Ray 1 from
    p - reach s n along s n for 2 reach; a first hit at t1 >= reach (or none) is the
    answer. Else ray 2 from p + reach s n along -s n, as far as that hit; t2 >= reach is
    the answer. Else surfaces lie on both sides: rays from p along s n (to what ray 2
    found) and -s n (to what ray 1 found), the nearer wins (the first on ties). Writes
    face (k,) int64 (-1: none), u, v and the signed distance along n, dist (k,)
    float32 (0 where none). Returns the number of rays cast.
    """
    rh, ui = _rayhit()
    two = np.float32(2.0) * reach
    margin = np.float32(1e-4) * reach
    rays = 0
    for i in range(p.shape[0]):
        s = side[i]
        px, py, pz = p[i, 0], p[i, 1], p[i, 2]
        dx, dy, dz = s * n[i, 0], s * n[i, 1], s * n[i, 2]
        t1, f1, u1, v1 = _ray(scene, rh, ui, px - reach * dx, py - reach * dy, pz - reach * dz, dx, dy, dz, two)
        rays += 1
        if t1 >= reach:
            if f1 >= 0:
                face[i], u[i], v[i], dist[i] = f1, u1, v1, s * (t1 - reach)
            else:
                face[i], u[i], v[i], dist[i] = -1, 0.0, 0.0, 0.0
            continue
        t2, f2, u2, v2 = _ray(scene, rh, ui, px + reach * dx, py + reach * dy, pz + reach * dz, -dx, -dy, -dz,
                              min(two - t1 + margin, two))
        rays += 1
        if t2 >= reach:
            if f2 >= 0:
                face[i], u[i], v[i], dist[i] = f2, u2, v2, -s * (t2 - reach)
            else:
                face[i], u[i], v[i], dist[i] = -1, 0.0, 0.0, 0.0
            continue
        ta, fa, ua, va = _ray(scene, rh, ui, px, py, pz, dx, dy, dz, min(reach - t2 + margin, reach))
        tb, fb, ub, vb = _ray(scene, rh, ui, px, py, pz, -dx, -dy, -dz, min(min(reach - t1 + margin, reach), ta))
        rays += 2
        if ta <= tb:
            tt, ff, uu, vv = ta, fa, ua, va
        else:
            tt, ff, uu, vv = -tb, fb, ub, vb
        if ff >= 0:
            face[i], u[i], v[i], dist[i] = ff, uu, vv, s * tt
        else:
            face[i], u[i], v[i], dist[i] = -1, 0.0, 0.0, 0.0
    return rays


#: Back faces a front-facing search steps through before it gives up (a miss).
MAX_BACK_FACES = 32


@njit(cache=True, nogil=True)
def first_front(scene, o, d, tfar, t, face, u, v, ng):  # pragma: no cover - compiled
    """The first front-facing hit along each ray: back faces (geometric normal . d >=
    0) are stepped through, at most ``MAX_BACK_FACES`` per ray.

    o, d (k, 3) float32, tfar (k,) float32. Writes t (k,) float32 (inf on miss), face
    (k,) int64 (-1), u, v (k,) float32 and ng (k, 3) float32, the hit face's geometric
    normal (Embree's Ng: cross(v1 - v0, v2 - v0), not unit; 0 on miss). Returns the
    rays cast. The normal comes with the hit: no read of per-face data, which would
    miss the cache on every ray of a large mesh.
    """
    rh, ui = _rayhit()
    rays = 0
    for i in range(o.shape[0]):
        ox, oy, oz, dx, dy, dz = o[i, 0], o[i, 1], o[i, 2], d[i, 0], d[i, 1], d[i, 2]
        tnear = np.float32(0.0)
        t[i], face[i], u[i], v[i] = np.float32(np.inf), -1, np.float32(0.0), np.float32(0.0)
        ng[i, 0], ng[i, 1], ng[i, 2] = 0.0, 0.0, 0.0
        for _ in range(MAX_BACK_FACES + 1):
            th, fh, uh, vh = _ray_from(scene, rh, ui, ox, oy, oz, dx, dy, dz, tnear, tfar[i])
            rays += 1
            if fh < 0:
                break
            if rh[12] * dx + rh[13] * dy + rh[14] * dz < 0.0:
                t[i], face[i], u[i], v[i] = th, fh, uh, vh
                ng[i, 0], ng[i, 1], ng[i, 2] = rh[12], rh[13], rh[14]
                break
            # Past this back face (a relative step: the next float's worth is not enough
            # where two faces meet at an edge hit by the ray).
            tnear = th + max(np.float32(1e-6) * abs(th), np.float32(1e-9))
    return rays


def warm_up() -> None:
    """Load the kernels (from the on-disk cache, or compile them) by calling them on zero
    rays with the dtypes callers pass; only once ``rays`` has made Embree's library
    visible to the JIT linker (a scene with a ``handle`` exists)."""
    f4 = np.float32
    none3, none = np.zeros((0, 3), f4), np.zeros(0, f4)
    trace_rays(0, none3, none3, none, none.copy(), np.zeros(0, np.int64), none.copy(), none.copy())
    nearest_along(0, none3, none3, none, f4(1.0), np.zeros(0, np.int64), none.copy(), none.copy(), none.copy())
    first_front(0, none3, none3, none, none.copy(), np.zeros(0, np.int64), none.copy(), none.copy(),
                np.zeros((0, 3), f4))
