"""Baking maps from a high-resolution mesh onto a low-poly mesh's atlas by ray casting.

For every covered texel sample (see ``raster``) the point p on the low-poly surface and
its interpolated frame (T, B, N as the shader builds it, ``tangents.fragment_frame``)
are computed, and the high-res surface nearest to p along +N or -N within the cage
distance wins (``nearest_surface``: one ray from the cage's far side through p, in the
direction where the texel's first sample found the surface, settles most samples;
``nearest_one_ray_first`` proves it equal to two rays from p). The high mesh's
interpolated shading normal at the hit is expressed in (T, B, N): the exact inverse of
the shader's decode ``n = x T + y B + z N``. Samples whose rays both miss are traced
again with a ``RETRY_CAGE`` times deeper cage, then with unbounded rays, then take the
nearest hit of rays in all directions (closest-point fallback, counted in the stats); any
still missing take the nearest vertex's normal and are counted as misses. Samples are averaged per texel,
then the gutter is filled (dilation + pull-push) so no background bleeds into charts at
any mip level.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.bake.images import by_rows, fill_gutter, image_pool
from meshlab_vis.bake.raster import TILE, UVSamples, rasterize_uv
from meshlab_vis.defaults import BAKE, MAX_TEXTURE_RES, MIN_TEXTURE_RES
from meshlab_vis.errors import BakeError, MeshError, OptionError
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.geometry.rays import RayScene, n_threads
from meshlab_vis.geometry.tangents import fragment_frame
from meshlab_vis.mesh import Mesh
from meshlab_vis.progress import Progress, silent

#: Bytes per texel sample the baker holds at its peak (positions, frames, hits).
BYTES_PER_SAMPLE = 120
#: Cage multiplier of the second pass for samples whose rays missed.
RETRY_CAGE = 4.0
#: Texel rows of the first sample offset traced first (one in GUESS_ROWS); the rest
#: guess their side from them.
GUESS_ROWS = 4
#: Samples traced and shaded per work item (cache-sized; items run on all cores).
SAMPLE_CHUNK = 1 << 18


@dataclass(frozen=True)
class BakeLight:
    """A light for light-map baking: a sphere of ``radius`` (0 = point light) at
    ``position`` (model units); ``samples`` shadow rays per texel sample for area lights."""

    position: tuple[float, float, float]
    radius: float = 0.0
    samples: int = 16


@dataclass(frozen=True, eq=False)
class BakeResult:
    """Baked maps, all indexed ``[y, x]`` with y growing with v, shape (res, res[, 3]).

    normal_ts : tangent-space unit normals; normal_os : object-space unit normals (None
    unless baked with ``object_space=True``);
    height : signed distance from the low surface to the high surface along N (model
    units, positive outward; gutter filled); ao : ambient occlusion in [0, 1] (1 =
    unoccluded) or None; light : direct irradiance factor cos(theta) * visibility in
    [0, 1] or None; coverage : fraction of each texel's samples inside a chart; miss :
    texels with at least one sample whose rays missed. ``stats`` holds timings, ray
    counts and miss counts.
    """

    normal_ts: np.ndarray
    normal_os: np.ndarray | None
    height: np.ndarray
    coverage: np.ndarray
    miss: np.ndarray
    ao: np.ndarray | None = None
    light: np.ndarray | None = None
    stats: dict = field(default_factory=dict)


def check_resolution(res: int, samples: int = 1) -> None:
    """Refuse sizes that are absurd, naming the memory they would take."""
    if not MIN_TEXTURE_RES <= res <= MAX_TEXTURE_RES:
        raise OptionError(f"--res {res}: use a map size between {MIN_TEXTURE_RES} and {MAX_TEXTURE_RES}")
    need = res * res * samples * BYTES_PER_SAMPLE
    if need > 16 * 1024**3:
        raise OptionError(
            f"--res {res} with {samples} samples needs about {need / 1024**3:.0f} GiB; "
            "lower --res or --samples"
        )


def default_cage(hausdorff_max: float, diagonal: float) -> float:
    """Cage distance (front = rear) from the measured Hausdorff distance."""
    return max(BAKE.cage_factor * hausdorff_max, BAKE.cage_min_rel * diagonal)


class _CornerData:
    """Per-corner float32 arrays: the low mesh's positions, normals and tangents in one
    (m, 3, 10) array and the high mesh's vertex normals per face corner (M, 3, 3), each
    gathered once per sample."""

    def __init__(self, low: Mesh, high: Mesh, high_n: np.ndarray):
        self.W = np.concatenate([low.V[low.F], low.N[low.F], low.tangents], axis=2).astype(np.float32)
        self.high_corner_N = np.take(high_n.astype(np.float32), high.F, axis=0)

    def _interpolate(self, face: np.ndarray, bary: np.ndarray):
        """Interpolated position (k, 3), normal (k, 3) and tangent (k, 4), float32."""
        k = face.shape[0]
        p, n, t4 = np.empty((k, 3), np.float32), np.empty((k, 3), np.float32), np.empty((k, 4), np.float32)
        kernels.interpolate(self.W, face, np.ascontiguousarray(bary, np.float32), p, n, t4)
        return p, n, t4

    def shade(self, face, u, v, T, B, N, ts: np.ndarray) -> np.ndarray:
        """Unit interpolated normals of the high mesh at hits (face, u, v), (k, 3)
        (face -1, no hit, gives face 0's); writes their tangent-space form into ts
        (k, 3)."""
        nh = np.empty((face.shape[0], 3), np.float32)
        kernels.shade_normals(self.high_corner_N, face, u, v, T, B, N, nh, ts)
        return nh

    def points_normals(self, face, bary):
        """Interpolated positions and (unnormalized) normals, (k, 3) each."""
        return self._interpolate(face, bary)[:2]

    def sample(self, face, bary):
        """Position p and the shader's frame T, B, N (``tangents.fragment_frame``) at
        samples, (k, 3) each."""
        p, n, t4 = self._interpolate(face, bary)
        T, B, N = (np.empty_like(n) for _ in range(3))
        if kernels.fragment_frames(n, t4, T, B, N):
            bad = ~np.any(T != 0.0, axis=1)
            T[bad], B[bad], N[bad] = fragment_frame(n[bad], t4[bad])
        return p, T, B, N

    def frames(self, face, bary):
        return self.sample(face, bary)[1:]


def _frame_around(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing unit ``n`` (k, 3) to an orthonormal frame."""
    helper = np.where(np.abs(n[:, :1]) < 0.9, np.float32([[1, 0, 0]]), np.float32([[0, 1, 0]]))
    a = np.cross(helper, n)
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    return a, np.cross(n, a)


def cosine_directions(n: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` stratified cosine-weighted directions about each unit normal.

    n : (k, 3). Returns (k, count, 3) unit vectors in the hemisphere of ``n``.
    """
    k = n.shape[0]
    strata = (np.arange(count) + rng.random((k, count))) / count
    r1, r2 = strata, rng.random((k, count))
    r = np.sqrt(r1)
    local = np.stack([r * np.cos(2 * np.pi * r2), r * np.sin(2 * np.pi * r2), np.sqrt(1.0 - r1)], axis=-1)
    a, b = _frame_around(n)
    return (local[..., 0:1] * a[:, None] + local[..., 1:2] * b[:, None] + local[..., 2:3] * n[:, None]).astype(np.float32)


def _ambient_occlusion(scene, q, nh, rays: int, distance: float, eps: float, rng) -> np.ndarray:
    dirs = cosine_directions(nh, rays, rng).reshape(-1, 3)
    origins = np.repeat(q + eps * nh, rays, axis=0)
    blocked = scene.occluded_serial(origins, dirs, distance)
    return 1.0 - blocked.reshape(-1, rays).mean(axis=1)


def _direct_light(scene, q, nh, light: BakeLight, eps: float, rng) -> np.ndarray:
    count = light.samples if light.radius > 0 else 1
    centre = np.asarray(light.position, np.float32)
    if light.radius > 0:
        g = rng.normal(size=(q.shape[0], count, 3)).astype(np.float32)
        targets = centre + light.radius * g / np.linalg.norm(g, axis=2, keepdims=True)
    else:
        targets = np.broadcast_to(centre, (q.shape[0], 1, 3))
    to = targets - q[:, None]
    length = np.linalg.norm(to, axis=2)
    dirs = to / np.maximum(length, 1e-30)[..., None]
    cos = np.clip(np.einsum("kj,ksj->ks", nh, dirs), 0.0, 1.0)
    origins = np.repeat(q + eps * nh, count, axis=0)
    blocked = scene.occluded_serial(origins, dirs.reshape(-1, 3), (length - 2 * eps).reshape(-1))
    return (cos * ~blocked.reshape(-1, count)).mean(axis=1)


@dataclass(frozen=True)
class _Extras:
    """What else to bake per sample: AO rays and distance, a light, the ray offset."""

    ao_rays: int = 0
    ao_distance: float = 0.0
    light: BakeLight | None = None
    eps: float = 1e-5
    seed: int = 0
    object_space: bool = True


@dataclass(frozen=True)
class _Nearest:
    """The hit nearest to each sample along its normal: high-res ``face`` (-1: none),
    barycentrics ``u``, ``v`` and the signed distance ``dist`` along N (0 where none)."""

    face: np.ndarray
    u: np.ndarray
    v: np.ndarray
    dist: np.ndarray

    @classmethod
    def empty(cls, k: int) -> "_Nearest":
        return cls(np.full(k, -1, np.int64), np.zeros(k, np.float32), np.zeros(k, np.float32), np.zeros(k, np.float32))

    def put(self, where: np.ndarray, hits, dist: np.ndarray) -> None:
        """Store ``hits`` (rays.Hits) at indices ``where`` with signed distances ``dist``."""
        self.face[where], self.u[where], self.v[where] = hits.face, hits.u, hits.v
        self.dist[where] = np.where(hits.face >= 0, dist, 0.0)


def nearest_two_rays(scene: RayScene, p: np.ndarray, n: np.ndarray, reach: float,
                     side: np.ndarray | None = None) -> _Nearest:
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
    result = _Nearest.empty(p.shape[0])
    signed = np.where(use_first, first.t, -second.t)
    result.put(slice(None), best, signed if side is None else side * signed)
    return result


def nearest_one_ray_first(scene: RayScene, p: np.ndarray, n: np.ndarray, reach: float,
                          side: np.ndarray) -> _Nearest:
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
    result = _Nearest.empty(k)
    if scene.handle is not None:  # the same steps per sample, compiled
        scene.wait()
        scene.count(kernels.nearest_along(scene.handle, np.ascontiguousarray(p, np.float32),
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


#: Ray directions of the closest-point fallback (a Fibonacci sphere), and samples per
#: work item of it.
FALLBACK_DIRECTIONS = 256
FALLBACK_BLOCK = 4096


def nearest_any_direction(scene: RayScene, p: np.ndarray):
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
                    side: np.ndarray | None = None) -> _Nearest:
    """Nearest hit within ``reach`` along +-n (:func:`nearest_two_rays`' result), with
    ``side`` (k,) = +-1 the guessed side of the nearest surface (+1: outward, default):
    :func:`nearest_one_ray_first` for a finite reach, two rays from p otherwise."""
    if side is None:
        side = np.ones(p.shape[0], np.float32)
    if not np.isfinite(reach):
        return nearest_two_rays(scene, p, n, reach, side)
    return nearest_one_ray_first(scene, p, n, reach, side)


def _shade_samples(corner: _CornerData, scene: RayScene, face, bary, cage, extras: _Extras, chunk_id: int = 0,
                   side: np.ndarray | None = None, closest: bool = False, clock: list | None = None,
                   out: np.ndarray | None = None, hit_out: np.ndarray | None = None):
    """Trace and shade one chunk of samples (runs on a worker thread).

    By default the nearest hit along +N or -N within ``cage`` wins
    (:func:`nearest_surface`, ``side`` its guess); with ``closest`` the nearest hit of
    rays in all directions (:func:`nearest_any_direction`: the closest-point fallback).
    ``clock`` gets this thread's CPU seconds for (frames, rays, shading) appended.
    ``out`` and ``hit_out`` (views of the caller's arrays) receive the results if given.

    Returns per-sample channels (k, c) float32 — tangent-space normal (3), signed
    distance along N (1), then object-space normal (3), AO (1) and light (1) if asked —
    and hit flags (k,) bool.
    """
    c0 = time.thread_time()
    p, T, B, N = corner.sample(face, bary)
    c1 = time.thread_time()
    if not closest:
        near = nearest_surface(scene, p, N, cage, side)
        hface, u, v, dist = near.face, near.u, near.v, near.dist
        q = p + dist[:, None] * N if (extras.ao_rays or extras.light is not None) else None
    else:
        hits, q = nearest_any_direction(scene, p)
        hface, u, v = hits.face, hits.u, hits.v
        dist = np.einsum("ki,ki->k", q - p, N).astype(np.float32)
    hit = np.greater_equal(hface, 0, out=hit_out)
    c2 = time.thread_time()
    n_out = 4 + 3 * extras.object_space + bool(extras.ao_rays) + (extras.light is not None)
    out = np.empty((p.shape[0], n_out), np.float32) if out is None else out
    nh = corner.shade(hface, u, v, T, B, N, out[:, 0:3])
    out[:, 3] = dist
    col = 4
    if extras.object_space:
        out[:, 4:7] = nh
        col = 7
    if extras.ao_rays or extras.light is not None:
        rng = np.random.default_rng([extras.seed, chunk_id])
        if extras.ao_rays:
            out[:, col] = _ambient_occlusion(scene, q, nh, extras.ao_rays, extras.ao_distance, extras.eps, rng)
            col += 1
        if extras.light is not None:
            out[:, col] = _direct_light(scene, q, nh, extras.light, extras.eps, rng)
    if clock is not None:
        clock.append((c1 - c0, c2 - c1, time.thread_time() - c2))
    return out, hit


def bake_maps(
    high: Mesh,
    low: Mesh,
    *,
    res: int = 2048,
    samples: int = 4,
    cage: float,
    ao_rays: int = 0,
    ao_distance: float | None = None,
    light: BakeLight | None = None,
    object_space: bool = True,
    scene: RayScene | None = None,
    progress: Progress | None = None,
    seed: int = 0,
) -> BakeResult:
    """Bake normal (tangent and object space), height, and optionally AO and light maps
    of ``high`` onto ``low``'s atlas.

    Parameters
    ----------
    high : Mesh
        Dense source mesh; its ``N`` are used at hits (computed if missing).
    low : Mesh
        Target with UVs, vertex normals and per-corner tangents.
    res : int
        Map size in texels (any size 16..16384, powers of two not required).
    samples : int
        Stratified samples per texel (1, 4, 9, 16).
    cage : float
        Front and rear ray distance from the low surface (model units).
    ao_rays : int
        Cosine-weighted occlusion rays per texel (spread over its samples); 0 = no AO.
    ao_distance : float, optional
        Occlusion ray length (default ``BAKE.ao_distance_rel`` of the bbox diagonal).
    light : BakeLight, optional
        Bake a light map of this light's direct irradiance with shadow rays.
    object_space : bool
        Also bake the object-space normal map (``normal_os``; None otherwise).
    scene : RayScene, optional
        A prebuilt acceleration structure over ``high`` (reused across bakes).

    Raises
    ------
    MeshError
        ``low`` lacks UVs, normals or tangents.
    BakeError
        More than ``BAKE.max_miss_fraction`` of the rays miss: the meshes do not overlap.
    """
    progress = progress or silent()
    check_resolution(res, samples)
    if not low.has_uv or low.tangents is None or low.N is None:
        raise MeshError("the low-poly mesh needs UVs, normals and tangents before baking")
    if not np.isfinite(cage) or cage <= 0:
        raise OptionError(f"cage distance must be positive, got {cage}")
    if ao_rays < 0 or ao_rays > 1024:
        raise OptionError(f"AO rays per texel must be between 0 and 1024, got {ao_rays}")
    diag = high.bbox_diagonal()
    extras = _Extras(
        ao_rays=int(np.ceil(ao_rays / samples)) if ao_rays else 0,
        ao_distance=float(ao_distance if ao_distance is not None else BAKE.ao_distance_rel * diag),
        light=light,
        eps=1e-5 * diag,
        seed=seed,
        object_space=object_space,
    )
    stats: dict = {"res": res, "samples": samples, "cage": float(cage)}
    t_start = time.perf_counter()

    if scene is None:
        # The BVH builds on Embree's threads while the atlas is rasterized here.
        scene = RayScene(high.V, high.F)
    high_n = high.N if high.N is not None else vertex_normals(high.V, high.F)

    t0 = time.perf_counter()
    progress.update(0.2, "rasterizing the atlas")
    uvs = rasterize_uv(low.UV, low.FUV, res, samples)
    stats["raster_s"] = time.perf_counter() - t0
    if uvs.face.size == 0:
        raise BakeError("the low-poly mesh's UV layout covers no texel; check its UVs")
    t0 = time.perf_counter()
    corner = _CornerData(low, high, high_n)
    kernels.warm_up(embree=scene.handle is not None)  # while the BVH builds
    stats["prepare_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    progress.update(0.3, "building the ray-tracing structure")
    scene.wait()
    stats["build_wait_s"] = time.perf_counter() - t0
    stats["build_s"] = scene.build_s

    t0, cpu0 = time.perf_counter(), time.process_time()
    progress.update(0.35, f"tracing {uvs.face.size:,} samples")
    n_samples = uvs.face.size
    rays_before = scene.rays_cast
    n_channels = 4 + 3 * object_space + bool(extras.ao_rays) + (light is not None)
    channels = np.empty((n_samples, n_channels), np.float32)
    hit = np.empty(n_samples, bool)
    # Three passes, each on all cores; every sample guesses the side of the nearest
    # surface, and a right guess costs one ray (nearest_one_ray_first). Every
    # GUESS_ROWS-th texel row of the first sample offset guesses outward; the other rows
    # of that offset guess the side found in the row below; the other offsets guess the
    # side their texel's first sample found (a sample is at most a texel away from it).
    first = int(uvs.offset_start[1])
    seed = (uvs.texel[:first] // res) % GUESS_ROWS == 0
    phases = [_pieces(np.flatnonzero(seed)), _pieces(np.flatnonzero(~seed)),
              [slice(first + a, first + b) for a, b in _spans_of(n_samples - first)]]
    n_items = sum(len(items) for items in phases)
    guess = np.ones(res * res, np.float32)
    done, clock = [0], []

    def work(item):
        index, (phase, at) = item
        side = guess[uvs.texel[at]] if phase else None
        args = corner, scene, uvs.face[at], uvs.bary[at], cage, extras, index
        if isinstance(at, slice):  # written in place
            _shade_samples(*args, side=side, clock=clock, out=channels[at], hit_out=hit[at])
        else:
            channels[at], hit[at] = _shade_samples(*args, side=side, clock=clock)
        done[0] += 1
        progress.update(0.35 + 0.45 * done[0] / n_items, "tracing")

    items = list(enumerate((phase, at) for phase, pieces in enumerate(phases) for at in pieces))
    with ThreadPoolExecutor(n_threads()) as pool:
        for phase in range(3):
            list(pool.map(work, [item for item in items if item[1][0] == phase]))
            if phase == 0:
                seeds = np.flatnonzero(seed)
                guess[uvs.texel[seeds]] = np.where(channels[seeds, 3] < 0, -1.0, 1.0)
                rows = np.arange(res) // GUESS_ROWS * GUESS_ROWS
                guess = guess.reshape(res, res)[rows].ravel()
            elif phase == 1:
                guess = np.ones(res * res, np.float32)
                guess[uvs.texel[:first]] = np.where(channels[:first, 3] < 0, -1.0, 1.0)
    stats["trace_s"] = time.perf_counter() - t0
    stats["trace_cpu_s"] = time.process_time() - cpu0  # all threads: robust to other load
    stats["trace_rays"] = int(scene.rays_cast - rays_before)
    # CPU seconds of all worker threads: interpolation and frames, ray casting (the
    # nearest-surface search), shading (hit normals, tangent space, AO and light rays).
    stats["frames_cpu_s"], stats["rays_cpu_s"], stats["shade_cpu_s"] = (float(x) for x in np.sum(clock, axis=0))

    miss_fraction = 1.0 - hit.mean()
    if miss_fraction > BAKE.max_miss_fraction:
        raise BakeError(
            f"{100 * miss_fraction:.0f}% of the bake rays found no high-res surface within the "
            f"cage ({cage:.4g}): the meshes do not overlap; check that LOW is a simplification "
            "of HIGH in the same coordinates, or enlarge the cage"
        )
    stats["retraced_samples"] = int((~hit).sum())
    stats["closest_point_samples"] = 0
    if not hit.all():
        # Second chance with a cage RETRY_CAGE times deeper, then with unbounded rays
        # (ear tips and other places where the LOD's normal runs nearly parallel to the
        # high surface, or where the LOD cuts far inside it).
        for attempt, reach in enumerate((cage * RETRY_CAGE, np.inf)):
            retry = np.flatnonzero(~hit)
            if retry.size == 0:
                break
            r_channels, r_hit = _shade_samples(
                corner, scene, uvs.face[retry], uvs.bary[retry], reach, extras, n_items + attempt
            )
            ok = retry[r_hit]
            channels[ok], hit[ok] = r_channels[r_hit], True
    t_retry = time.perf_counter()
    if not hit.all():
        # Closest-point fallback: the nearest hit of rays in all directions.
        lost = np.flatnonzero(~hit)
        blocks = [lost[a:a + FALLBACK_BLOCK] for a in range(0, lost.size, FALLBACK_BLOCK)]

        def fallback(item):
            index, idx = item
            return idx, *_shade_samples(corner, scene, uvs.face[idx], uvs.bary[idx], 0.0, extras,
                                        n_items + 2 + index, closest=True)

        with ThreadPoolExecutor(n_threads()) as pool:
            for idx, r_channels, r_hit in pool.map(fallback, enumerate(blocks)):
                stats["closest_point_samples"] += int(r_hit.sum())
                channels[idx[r_hit]], hit[idx[r_hit]] = r_channels[r_hit], True
    if not hit.all():
        # Nothing found even then (no surface in any direction): the nearest vertex's
        # normal, counted as a miss; no AO or light there (fully open, fully lit).
        from scipy.spatial import cKDTree

        lost = np.flatnonzero(~hit)
        p_miss, n_miss = corner.points_normals(uvs.face[lost], uvs.bary[lost])
        nearest = cKDTree(high.V).query(p_miss, workers=-1)[1]
        nh = high_n[nearest].astype(np.float32)
        T, B, N = corner.frames(uvs.face[lost], uvs.bary[lost])
        channels[lost, 0:3] = np.column_stack([np.sum(nh * T, 1), np.sum(nh * B, 1), np.sum(nh * N, 1)])
        channels[lost, 3] = np.sum((high.V[nearest] - p_miss) * n_miss, axis=1)
        if object_space:
            channels[lost, 4:7] = nh
        channels[lost, 4 + 3 * object_space:] = 1.0
    stats["retry_s"] = time.perf_counter() - t_retry
    stats["rays"] = int(scene.rays_cast - rays_before)
    stats["rays_per_s"] = stats["rays"] / max(stats["trace_s"], 1e-9)

    t0 = time.perf_counter()
    progress.update(0.85, "filling gutters")
    with image_pool() as pool:
        means, counts = _texel_mean(uvs, channels, res, pool)
        coverage = counts / samples
        covered = counts > 0
        # One gutter fill for all maps at once.
        stacked = fill_gutter(means, covered, BAKE.dilate_texels, pool=pool, overwrite=True)
        normal_ts = _unit(stacked[..., 0:3], pool)
        normal_os = _unit(stacked[..., 4:7], pool) if object_space else None
    miss = np.zeros(res * res, bool)
    miss[uvs.texel[~hit]] = True
    stats["fill_s"] = time.perf_counter() - t0
    extra = iter(range(4 + 3 * object_space, n_channels))
    ao_map = np.clip(stacked[..., next(extra)], 0, 1) if extras.ao_rays else None
    light_map = np.clip(stacked[..., next(extra)], 0, 1) if light is not None else None

    stats.update(
        samples_total=int(n_samples),
        miss_samples=int((~hit).sum()),
        miss_texels=int(miss.sum()),
        covered_texels=int(covered.sum()),
        coverage=float(covered.mean()),
        time_s=time.perf_counter() - t_start,
    )
    return BakeResult(
        normal_ts=normal_ts,
        normal_os=normal_os,
        height=stacked[..., 3].astype(np.float32),
        coverage=coverage,
        miss=miss.reshape(res, res),
        ao=ao_map,
        light=light_map,
        stats=stats,
    )


def _spans_of(k: int) -> list[tuple[int, int]]:
    """[0, k) in work items of at most SAMPLE_CHUNK, as many as a multiple of the
    thread count and of equal size (no thread waits long at the end of a pass)."""
    threads = n_threads()
    items = -(-k // (SAMPLE_CHUNK * threads)) * threads
    bounds = np.linspace(0, k, items + 1).astype(np.int64)
    return [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


def _pieces(index: np.ndarray) -> list[np.ndarray]:
    """Sample indices in work items (``_spans_of``)."""
    return [index[a:b] for a, b in _spans_of(index.size)]


def _texel_mean(uvs: UVSamples, values: np.ndarray, res: int, pool=None) -> tuple[np.ndarray, np.ndarray]:
    """Mean of sample values per texel, (res, res, c) float32 (zero where uncovered),
    and the samples per texel (res, res) float32; bands of texel rows run on ``pool``'s
    threads (the samples of a band of tile rows are one index range per offset)."""
    means = np.zeros((res * res, values.shape[1]), np.float32)
    counts = np.zeros(res * res, np.float32)

    def bands(b0, b1):
        t0, t1 = min(b0 * TILE, res) * res, min(b1 * TILE, res) * res
        starts, stops = (np.ascontiguousarray(uvs.band_start[:, b]) for b in (b0, b1))
        kernels.texel_means(uvs.texel, values, starts, stops, t0, t1, means, counts)

    by_rows(bands, uvs.band_start.shape[1] - 1, pool=pool)
    return means.reshape(res, res, values.shape[1]), counts.reshape(res, res)


def _unit(v: np.ndarray, pool=None) -> np.ndarray:
    """Unit vectors along v (h, w, 3) float32, (h, w, 3) float32; +z where v is zero."""
    out = np.empty(v.shape, np.float32)
    by_rows(kernels.unit_rows, v.shape[0], v, out, pool=pool)
    return out
