"""Samples whose rays found no high-res surface within the cage, recovered.

In order, each step for the samples still missing: rays along +-N with a cage
``RETRY_CAGE`` times deeper, then unbounded (ear tips and other places where the LOD's
normal runs nearly parallel to the high surface, or where the LOD cuts far inside it);
the nearest hit of rays in all directions (closest-point fallback); the nearest high
vertex's normal (no surface in any direction), counted as a miss.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from meshlab_vis.bake.raster import UVSamples
from meshlab_vis.bake.samples import SampleBaker
from meshlab_vis.geometry.rays import n_threads

#: Cage multiplier of the second pass for samples whose rays missed.
RETRY_CAGE = 4.0
#: Samples per work item of the closest-point fallback.
FALLBACK_BLOCK = 4096


def recover_misses(baker: SampleBaker, uvs: UVSamples, channels: np.ndarray, hit: np.ndarray, cage: float,
                   first_chunk: int, high_V: np.ndarray, high_n: np.ndarray) -> dict:
    """Fill the channels of samples where ``hit`` is False, in place (``hit`` becomes
    True where a surface was found after all).

    channels : (k, width) float32, hit : (k,) bool, as the trace left them; ``cage`` its
    ray distance; chunks are numbered from ``first_chunk`` on (``first_chunk`` and the
    next for the retries, then one per fallback block). high_V, high_n : (n, 3) the high
    mesh's vertices and vertex normals. Returns the stats ``retraced_samples``,
    ``closest_point_samples`` and ``retry_s`` (seconds after the retries).
    """
    stats = {"retraced_samples": int((~hit).sum()), "closest_point_samples": 0}
    if not hit.all():
        retry_deeper(baker, uvs, channels, hit, cage, first_chunk)
    t_retry = time.perf_counter()
    if not hit.all():
        stats["closest_point_samples"] = closest_point_fallback(baker, uvs, channels, hit, first_chunk + 2)
    if not hit.all():
        nearest_vertex_fallback(baker, uvs, channels, hit, high_V, high_n)
    stats["retry_s"] = time.perf_counter() - t_retry
    return stats


def retry_deeper(baker: SampleBaker, uvs: UVSamples, channels: np.ndarray, hit: np.ndarray, cage: float,
                 first_chunk: int) -> None:
    """Trace the missing samples again along +-N within ``RETRY_CAGE`` cage, then
    without bound (chunks ``first_chunk`` and ``first_chunk + 1``); in place."""
    for attempt, reach in enumerate((cage * RETRY_CAGE, np.inf)):
        retry = np.flatnonzero(~hit)
        if retry.size == 0:
            break
        r_channels, r_hit = baker.bake(uvs.face[retry], uvs.bary[retry], reach, first_chunk + attempt)
        ok = retry[r_hit]
        channels[ok], hit[ok] = r_channels[r_hit], True


def closest_point_fallback(baker: SampleBaker, uvs: UVSamples, channels: np.ndarray, hit: np.ndarray,
                           first_chunk: int) -> int:
    """Bake the missing samples from the nearest hit of rays in all directions, blocks
    of ``FALLBACK_BLOCK`` on all cores (chunks from ``first_chunk`` on); in place.
    Returns how many found a surface."""
    lost = np.flatnonzero(~hit)
    blocks = [lost[a:a + FALLBACK_BLOCK] for a in range(0, lost.size, FALLBACK_BLOCK)]

    def fallback(item):
        index, idx = item
        return idx, *baker.bake(uvs.face[idx], uvs.bary[idx], 0.0, first_chunk + index, closest=True)

    found = 0
    with ThreadPoolExecutor(n_threads()) as pool:
        for idx, r_channels, r_hit in pool.map(fallback, enumerate(blocks)):
            found += int(r_hit.sum())
            channels[idx[r_hit]], hit[idx[r_hit]] = r_channels[r_hit], True
    return found


def nearest_vertex_fallback(baker: SampleBaker, uvs: UVSamples, channels: np.ndarray, hit: np.ndarray,
                            high_V: np.ndarray, high_n: np.ndarray) -> None:
    """The missing samples (no surface in any direction) take the nearest high vertex's
    normal, its distance along the low normal and its colour (at a face corner it
    belongs to); AO and light as fully open and lit. In place; ``hit`` stays False there
    (they count as misses)."""
    from scipy.spatial import cKDTree

    layout = baker.options.layout
    lost = np.flatnonzero(~hit)
    p_miss, n_miss = baker.corner.points_normals(uvs.face[lost], uvs.bary[lost])
    nearest = cKDTree(high_V).query(p_miss, workers=-1)[1]
    nh = high_n[nearest].astype(np.float32)
    T, B, N = baker.corner.frames(uvs.face[lost], uvs.bary[lost])
    channels[lost, layout.slice("normal_ts")] = np.column_stack([np.sum(nh * T, 1), np.sum(nh * B, 1),
                                                                 np.sum(nh * N, 1)])
    channels[lost, layout.column("height")] = np.sum((high_V[nearest] - p_miss) * n_miss, axis=1)
    if "normal_os" in layout:
        channels[lost, layout.slice("normal_os")] = nh
    for name in ("ao", "light"):
        if name in layout:
            channels[lost, layout.column(name)] = 1.0
    if "basecolor" in layout:
        face, u, v = vertex_corners(baker.corner.high_F, nearest)
        colour = np.empty((lost.size, 4), np.float32)
        baker.corner.colours(uvs.face[lost], face, u, v, colour)
        channels[lost, layout.slice("basecolor")] = colour


def vertex_corners(F: np.ndarray, vertices: np.ndarray):
    """A face corner at each vertex: (face (k,) int64, u (k,), v (k,) float32 the
    barycentrics of corners 1 and 2 that put the point on that vertex)."""
    face_of = np.zeros(int(F.max()) + 1, np.int64)
    corner_of = np.zeros(int(F.max()) + 1, np.int64)
    m = F.shape[0]
    face_of[F.ravel()] = np.repeat(np.arange(m), 3)
    corner_of[F.ravel()] = np.tile(np.arange(3), m)
    c = corner_of[vertices]
    return face_of[vertices], (c == 1).astype(np.float32), (c == 2).astype(np.float32)
