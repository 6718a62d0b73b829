"""The high-res surface nearest to points along a line, and in any direction.

The baker looks for the surface nearest to each texel sample p along +N or -N within
the cage distance (:func:`nearest_surface`): one ray from the cage's far side through p,
in the direction where the surface is guessed to lie, settles most samples
(:func:`nearest_one_ray_first`, equal to two rays from p, :func:`nearest_two_rays`).
Where no surface lies along the normal, :func:`nearest_any_direction` estimates the
closest surface point with rays in all directions.

The cage rule (:func:`first_front_hit`) asks another question: which surface a viewer
sees from outside the LOD, within the cage. Each ray runs from the sample's point on the
cage inwards, and the first face turned towards it wins; back faces (the inside of a
shell the cage point lies in, the far side of a sheet) are passed through.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.geometry import ray_kernels
from meshlab_vis.geometry.rays import Hits, RayScene


@dataclass(frozen=True)
class Nearest:
    """The hit nearest to each sample along its normal: high-res ``face`` (-1: none),
    barycentrics ``u``, ``v`` and the signed distance ``dist`` along N (0 where none)."""

    face: np.ndarray
    u: np.ndarray
    v: np.ndarray
    dist: np.ndarray

    @classmethod
    def empty(cls, k: int) -> Nearest:
        return cls(np.full(k, -1, np.int64), np.zeros(k, np.float32), np.zeros(k, np.float32), np.zeros(k, np.float32))

    def put(self, where: np.ndarray, hits: Hits, dist: np.ndarray) -> None:
        """Store ``hits`` (rays.Hits) at indices ``where`` with signed distances ``dist``."""
        self.face[where], self.u[where], self.v[where] = hits.face, hits.u, hits.v
        self.dist[where] = np.where(hits.face >= 0, dist, 0.0)


def nearest_two_rays(scene: RayScene, p: np.ndarray, n: np.ndarray, reach: float,
                     side: np.ndarray | None = None) -> Nearest:
    """Nearest hit within ``reach`` of each point along +n or -n: one ray each way from
    p, the second only as long as the first one's hit; the first ray wins ties.

    p, n : (k, 3) float32, n unit. ``reach`` may be infinite. ``side`` (k,) = +1 or -1
    picks the first ray's direction (+n if not given): when it guesses the side of the
    nearest surface, the second ray is short.
    """
    sn = n if side is None else side.astype(np.float32)[:, None] * n
    first = scene.intersect_serial(p, sn, reach)
    second = scene.intersect_serial(p, -sn, np.minimum(reach, first.t))
    best, use_first = _nearer(first, second)
    result = Nearest.empty(p.shape[0])
    signed = np.where(use_first, first.t, -second.t)
    result.put(slice(None), best, signed if side is None else side * signed)
    return result


def nearest_one_ray_first(scene: RayScene, p: np.ndarray, n: np.ndarray, reach: float,
                          side: np.ndarray) -> Nearest:
    """:func:`nearest_two_rays` for a finite ``reach``, mostly with one ray per point.

    ``side`` (k,) = +1 or -1 guesses where the nearest surface lies (s = side). Ray 1
    starts at p - reach s n and runs along s n for 2 reach. Its first hit at t1 >= reach
    lies at or beyond p, so nothing lies on the other side within reach, and it is the
    nearest hit on the guessed side (or there is none at all): done. Otherwise (t1 <
    reach) a surface lies on the other side; ray 2 starts at p + reach s n along -s n,
    as far as that surface: a first hit at t2 >= reach proves the guessed side empty and
    is the nearest hit on the other side. Only where surfaces lie on both sides (t2 <
    reach) are the two rays of :func:`nearest_two_rays` cast from p, bounded by what
    rays 1 and 2 found. A good guess costs one ray, a wrong one two.
    """
    k = p.shape[0]
    side = np.ascontiguousarray(side, np.float32)
    result = Nearest.empty(k)
    if scene.handle is not None:  # the same steps per sample, compiled
        scene.wait()
        scene.count(ray_kernels.nearest_along(scene.handle, np.ascontiguousarray(p, np.float32),
                                              np.ascontiguousarray(n, np.float32), side, np.float32(reach),
                                              result.face, result.u, result.v, result.dist))
        return result
    o, sn = np.empty_like(p), np.empty_like(p)
    kernels.through_rays(p, n, side, np.float32(reach), o, sn)
    first = scene.intersect_serial(o, sn, 2.0 * reach)
    rest = np.empty(k, np.int64)
    rest = rest[:kernels.settle_through_hits(first.t, first.face, first.u, first.v, side, np.float32(reach),
                                             result.face, result.u, result.v, result.dist, rest)]
    if rest.size == 0:
        return result
    s = side[:, None]
    margin = np.float32(1e-4 * reach)
    t1 = first.t[rest]
    p2, sn2, s2 = p[rest], sn[rest], s[rest, 0]
    second = scene.intersect_serial(p2 + reach * sn2, -sn2, np.minimum(2.0 * reach - t1 + margin, 2.0 * reach))
    done2 = second.t >= reach
    where = np.flatnonzero(done2)
    result.put(rest[where], _hits_at(second, where), -s2[where] * (second.t[where] - reach))
    both = np.flatnonzero(~done2)
    if both.size == 0:
        return result
    # Surfaces on both sides: the nearest on each, from p.
    pb, snb, sb = p2[both], sn2[both], s2[both]
    ahead = scene.intersect_serial(pb, snb, np.minimum(reach - second.t[both] + margin, reach))
    behind = scene.intersect_serial(pb, -snb, np.minimum(np.minimum(reach - t1[both] + margin, reach), ahead.t))
    best, use_ahead = _nearer(ahead, behind)
    result.put(rest[both], best, sb * np.where(use_ahead, ahead.t, -behind.t))
    return result


def _nearer(first, second):
    """Per ray pair the nearer of two rays.Hits (the first on ties), and where that is
    the first."""
    use_first = first.t <= second.t
    pairs = zip((first.t, first.face, first.u, first.v), (second.t, second.face, second.u, second.v))
    return type(first)(*(np.where(use_first, a, b) for a, b in pairs)), use_first


def _hits_at(hits, where):
    return type(hits)(hits.t[where], hits.face[where], hits.u[where], hits.v[where])


#: Ray directions of the closest-point search (a Fibonacci sphere).
FALLBACK_DIRECTIONS = 256


def nearest_any_direction(scene: RayScene, p: np.ndarray) -> tuple[Hits, np.ndarray]:
    """The nearest hit to each point among ``FALLBACK_DIRECTIONS`` unbounded rays
    spread evenly over the sphere: an estimate of the closest surface point (within the
    directions' spacing, about 13 degrees) that always lands exactly on the surface.

    Returns (hits, q): rays.Hits of the nearest hit per point (face -1 if every ray
    missed) and the hit points (k, 3) float32 (p where none).
    """
    m = FALLBACK_DIRECTIONS
    i = np.arange(m) + 0.5
    z = 1.0 - 2.0 * i / m
    phi = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    dirs = np.column_stack([r * np.cos(phi), r * np.sin(phi), z]).astype(np.float32)
    k = p.shape[0]
    hits = scene.intersect_serial(np.repeat(p, m, axis=0), np.tile(dirs, (k, 1)))
    best = np.argmin(hits.t.reshape(k, m), axis=1)
    pick = np.arange(k) * m + best
    nearest = type(hits)(hits.t[pick], hits.face[pick], hits.u[pick], hits.v[pick])
    q = p + np.where(nearest.hit, nearest.t, 0.0)[:, None].astype(np.float32) * dirs[best]
    return nearest, q


def nearest_surface(scene: RayScene, p: np.ndarray, n: np.ndarray, reach: float,
                    side: np.ndarray | None = None) -> Nearest:
    """Nearest hit within ``reach`` along +-n (:func:`nearest_two_rays`' result), with
    ``side`` (k,) = +-1 the guessed side of the nearest surface (+1: outward, default):
    :func:`nearest_one_ray_first` for a finite reach, two rays from p otherwise."""
    if side is None:
        side = np.ones(p.shape[0], np.float32)
    if not np.isfinite(reach):
        return nearest_two_rays(scene, p, n, reach, side)
    return nearest_one_ray_first(scene, p, n, reach, side)


def first_front_hit(scene: RayScene, face_n: np.ndarray, o: np.ndarray, d: np.ndarray,
                    tfar: np.ndarray) -> tuple[Hits, np.ndarray]:
    """The first hit on a front face (face normal . d < 0) along each ray, back faces
    passed through (at most ``ray_kernels.MAX_BACK_FACES`` per ray).

    face_n : (m, 3) float32 the high mesh's face normals cross(v1 - v0, v2 - v0) (read
    only where the scene has no handle: the compiled search has Embree's, the same
    vectors); o, d : (k, 3) float32 ray origins and directions; tfar : (k,) float32 ray
    lengths (in units of |d|). Returns rays.Hits (face -1 where no front face lies
    within tfar) and the hit faces' normals (k, 3) float32 (not unit; 0 on a miss).
    """
    k = o.shape[0]
    o, d = np.ascontiguousarray(o, np.float32), np.ascontiguousarray(d, np.float32)
    tfar = np.ascontiguousarray(tfar, np.float32)
    if scene.handle is not None:
        scene.wait()
        t, face = np.empty(k, np.float32), np.empty(k, np.int64)
        u, v, ng = np.empty(k, np.float32), np.empty(k, np.float32), np.empty((k, 3), np.float32)
        scene.count(ray_kernels.first_front(scene.handle, o, d, tfar, t, face, u, v, ng))
        return Hits(t, face, u, v), ng
    # The same steps, batch by batch, through embreex: the rays that met a back face
    # start again just past it.
    result = Hits(np.full(k, np.inf, np.float32), np.full(k, -1, np.int64), np.zeros(k, np.float32),
                  np.zeros(k, np.float32))
    todo, start = np.arange(k), np.zeros(k, np.float32)
    for _ in range(ray_kernels.MAX_BACK_FACES + 1):
        if todo.size == 0:
            break
        s = start[todo]
        hits = scene.intersect_serial(o[todo] + s[:, None] * d[todo], d[todo], tfar[todo] - s)
        front = hits.hit & (np.einsum("ij,ij->i", face_n[np.maximum(hits.face, 0)], d[todo]) < 0)
        done = todo[front]
        result.t[done], result.face[done] = hits.t[front] + s[front], hits.face[front]
        result.u[done], result.v[done] = hits.u[front], hits.v[front]
        back = hits.hit & ~front
        start[todo[back]] = s[back] + hits.t[back] + np.maximum(1e-6 * (s[back] + hits.t[back]), 1e-9)
        todo = todo[back]
    ng = np.where(result.hit[:, None], face_n[np.maximum(result.face, 0)], 0.0).astype(np.float32)
    return result, ng
