"""Baking maps from a high-resolution mesh onto a low-poly mesh's atlas by ray casting.

For every covered texel sample (see ``raster``) the point p on the low-poly surface and
its interpolated frame (T, B, N as the shader builds it, ``tangents.fragment_frame``)
are computed; two rays leave p, outward along N up to the cage's front distance and
inward up to its rear distance, and the hit nearest to p wins. The high mesh's
interpolated shading normal at the hit is expressed in (T, B, N): the exact inverse of
the shader's decode ``n = x T + y B + z N``. Samples whose rays both miss are traced
again with a ``RETRY_CAGE`` times deeper cage, then with unbounded rays, then with a ray
toward the nearest high-res vertex (closest-point fallback, counted in the stats); any
still missing take that vertex's normal and are counted as misses. Samples are averaged per texel,
then the gutter is filled (dilation + pull-push) so no background bleeds into charts at
any mip level.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from meshlab_vis.bake.images import fill_gutter
from meshlab_vis.bake.raster import UVSamples, rasterize_uv
from meshlab_vis.bake.rays import RayScene, n_threads
from meshlab_vis.defaults import BAKE, MAX_TEXTURE_RES, MIN_TEXTURE_RES
from meshlab_vis.errors import BakeError, MeshError, OptionError
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.geometry.tangents import fragment_frame
from meshlab_vis.mesh import Mesh
from meshlab_vis.progress import Progress, silent

#: Bytes per texel sample the baker holds at its peak (positions, frames, hits).
BYTES_PER_SAMPLE = 120
#: Cage multiplier of the second pass for samples whose rays missed.
RETRY_CAGE = 4.0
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
    """Per-corner float32 arrays of the low mesh (positions, normals, tangents in one
    (m, 3, 10) array, gathered once per sample) and the high mesh's faces and normals."""

    def __init__(self, low: Mesh, high: Mesh, high_n: np.ndarray):
        self.W = np.concatenate([low.V[low.F], low.N[low.F], low.tangents], axis=2).astype(np.float32)
        self.high_F = high.F
        self.high_N = high_n.astype(np.float32)

    def _interpolate(self, face: np.ndarray, bary: np.ndarray) -> np.ndarray:
        v = self.W[face]
        out = bary[:, 0:1] * v[:, 0]
        out += bary[:, 1:2] * v[:, 1]
        out += bary[:, 2:3] * v[:, 2]
        return out

    def points_normals(self, face, bary):
        """Interpolated positions and (unnormalized) normals, (k, 3) each."""
        s = self._interpolate(face, bary)
        return s[:, 0:3], s[:, 3:6]

    def sample(self, face, bary):
        """Position p and the shader's frame T, B, N at samples, (k, 3) each."""
        s = self._interpolate(face, bary)
        T, B, N = fragment_frame(s[:, 3:6], s[:, 6:10])
        return s[:, 0:3], T, B, N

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


def _shade_samples(corner: _CornerData, scene: RayScene, face, bary, cage, extras: _Extras, chunk_id: int = 0,
                   toward: np.ndarray | None = None):
    """Trace and shade one chunk of samples (runs on a worker thread).

    By default two rays leave each sample along +N and -N up to ``cage`` and the nearer
    hit wins; with ``toward`` (k, 3) one ray goes from each sample to that point (the
    nearest high-res vertex: the closest-point fallback, traced to get an exact hit).

    Returns per-sample channels (k, c) float32 — tangent-space normal (3), signed
    distance along N (1), then object-space normal (3), AO (1) and light (1) if asked —
    and hit flags (k,) bool.
    """
    p, T, B, N = corner.sample(face, bary)
    if toward is None:
        out_hits = scene.intersect_serial(p, N, cage)
        # Only an inward hit nearer than the outward one matters: shorter rays, less
        # traversal.
        in_hits = scene.intersect_serial(p, -N, np.minimum(cage, out_hits.t))
        use_out = out_hits.t <= in_hits.t
        hface = np.where(use_out, out_hits.face, in_hits.face)
        u = np.where(use_out, out_hits.u, in_hits.u)
        v = np.where(use_out, out_hits.v, in_hits.v)
        dist = np.where(use_out, out_hits.t, -in_hits.t)
        hit = hface >= 0
        dist = np.where(hit, dist, 0.0).astype(np.float32)
        q = p + dist[:, None] * N
    else:
        d = (toward - p).astype(np.float32)
        length = np.maximum(np.linalg.norm(d, axis=1), 1e-30)
        d /= length[:, None]
        hits = scene.intersect_serial(p, d, 2.0 * length)
        hface, u, v, hit = hits.face, hits.u, hits.v, hits.hit
        q = p + np.where(hit, hits.t, 0.0)[:, None].astype(np.float32) * d
        dist = np.einsum("ki,ki->k", q - p, N).astype(np.float32)
    hb = np.column_stack([1.0 - u - v, u, v]).astype(np.float32)
    fh = corner.high_F[np.maximum(hface, 0)]
    hn = corner.high_N
    nh = hb[:, 0:1] * hn[fh[:, 0]] + hb[:, 1:2] * hn[fh[:, 1]] + hb[:, 2:3] * hn[fh[:, 2]]
    nh /= np.maximum(np.sqrt(np.einsum("ki,ki->k", nh, nh)), 1e-30)[:, None]
    columns = [np.einsum("ki,ki->k", nh, T), np.einsum("ki,ki->k", nh, B), np.einsum("ki,ki->k", nh, N), dist]
    if extras.object_space:
        columns += [nh[:, 0], nh[:, 1], nh[:, 2]]
    if extras.ao_rays or extras.light is not None:
        rng = np.random.default_rng([extras.seed, chunk_id])
        if extras.ao_rays:
            columns.append(_ambient_occlusion(scene, q, nh, extras.ao_rays, extras.ao_distance, extras.eps, rng))
        if extras.light is not None:
            columns.append(_direct_light(scene, q, nh, extras.light, extras.eps, rng))
    return np.column_stack(columns).astype(np.float32), hit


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

    t0 = time.perf_counter()
    if scene is None:
        scene = RayScene(high.V, high.F)
    stats["build_s"] = time.perf_counter() - t0
    high_n = high.N if high.N is not None else vertex_normals(high.V, high.F)

    t0 = time.perf_counter()
    progress.update(0.2, "rasterizing the atlas")
    uvs = rasterize_uv(low.UV, low.FUV, res, samples)
    stats["raster_s"] = time.perf_counter() - t0
    if uvs.face.size == 0:
        raise BakeError("the low-poly mesh's UV layout covers no texel; check its UVs")

    t0 = time.perf_counter()
    progress.update(0.35, f"tracing {2 * uvs.face.size:,} rays")
    corner = _CornerData(low, high, high_n)
    n_samples = uvs.face.size
    rays_before = scene.rays_cast
    spans = [(a, min(a + SAMPLE_CHUNK, n_samples)) for a in range(0, n_samples, SAMPLE_CHUNK)]
    n_channels = 4 + 3 * object_space + bool(extras.ao_rays) + (light is not None)
    channels = np.empty((n_samples, n_channels), np.float32)
    hit = np.empty(n_samples, bool)
    done = [0]

    def work(item):
        index, (a, b) = item
        channels[a:b], hit[a:b] = _shade_samples(corner, scene, uvs.face[a:b], uvs.bary[a:b], cage, extras, index)
        done[0] += 1
        progress.update(0.35 + 0.45 * done[0] / len(spans), "tracing")

    with ThreadPoolExecutor(n_threads()) as pool:
        list(pool.map(work, enumerate(spans)))
    stats["trace_s"] = time.perf_counter() - t0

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
        for attempt, reach in enumerate((cage * RETRY_CAGE, 1e30)):
            retry = np.flatnonzero(~hit)
            if retry.size == 0:
                break
            r_channels, r_hit = _shade_samples(
                corner, scene, uvs.face[retry], uvs.bary[retry], reach, extras, len(spans) + attempt
            )
            ok = retry[r_hit]
            channels[ok], hit[ok] = r_channels[r_hit], True
    tree = None
    if not hit.all():
        # Closest-point fallback: a ray toward the nearest high-res vertex, which hits
        # the surface there (exact position and interpolated normal).
        from scipy.spatial import cKDTree

        tree = cKDTree(high.V)
        lost = np.flatnonzero(~hit)
        p_miss, _ = corner.points_normals(uvs.face[lost], uvs.bary[lost])
        _, nearest = tree.query(p_miss, workers=-1)
        r_channels, r_hit = _shade_samples(corner, scene, uvs.face[lost], uvs.bary[lost], 0.0, extras,
                                           len(spans) + 2, toward=high.V[nearest])
        stats["closest_point_samples"] = int(r_hit.sum())
        channels[lost[r_hit]], hit[lost[r_hit]] = r_channels[r_hit], True
    if not hit.all():
        # Nothing found even then (degenerate geometry): the nearest vertex's normal,
        # counted as a miss; no AO or light there (fully open, fully lit).
        lost = np.flatnonzero(~hit)
        p_miss, n_miss = corner.points_normals(uvs.face[lost], uvs.bary[lost])
        _, nearest = tree.query(p_miss, workers=-1)
        nh = high_n[nearest].astype(np.float32)
        T, B, N = corner.frames(uvs.face[lost], uvs.bary[lost])
        channels[lost, 0:3] = np.column_stack([np.sum(nh * T, 1), np.sum(nh * B, 1), np.sum(nh * N, 1)])
        channels[lost, 3] = np.sum((high.V[nearest] - p_miss) * n_miss, axis=1)
        if object_space:
            channels[lost, 4:7] = nh
        channels[lost, 4 + 3 * object_space:] = 1.0
    stats["rays"] = int(scene.rays_cast - rays_before)
    stats["rays_per_s"] = stats["rays"] / max(stats["trace_s"], 1e-9)

    t0 = time.perf_counter()
    progress.update(0.85, "filling gutters")
    coverage = uvs.coverage()
    covered = coverage > 0
    # One gutter fill for all maps at once.
    stacked = fill_gutter(_texel_mean(uvs, channels, res), covered, BAKE.dilate_texels)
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
        normal_ts=_unit(stacked[..., 0:3], fallback=(0.0, 0.0, 1.0)).astype(np.float32),
        normal_os=_unit(stacked[..., 4:7], fallback=(0.0, 0.0, 1.0)).astype(np.float32) if object_space else None,
        height=stacked[..., 3].astype(np.float32),
        coverage=coverage.astype(np.float32),
        miss=miss.reshape(res, res),
        ao=ao_map,
        light=light_map,
        stats=stats,
    )


def _texel_mean(uvs: UVSamples, values: np.ndarray, res: int) -> np.ndarray:
    """Mean of sample values per texel, (res, res, c) float32; zero where uncovered.

    Samples are sorted by texel, so each texel's samples are one contiguous segment.
    """
    starts = np.flatnonzero(np.r_[True, np.diff(uvs.texel) != 0])
    counts = np.diff(np.r_[starts, uvs.texel.size])
    sums = np.add.reduceat(values, starts, axis=0)
    out = np.zeros((res * res, values.shape[1]), np.float32)
    out[uvs.texel[starts]] = sums / counts[:, None]
    return out.reshape(res, res, values.shape[1])


def _unit(v: np.ndarray, fallback) -> np.ndarray:
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    out = np.where(length > 1e-12, v / np.maximum(length, 1e-12), np.asarray(fallback))
    return out
