"""Baking maps from a high-resolution mesh onto a low-poly mesh's atlas by ray casting.

For every covered texel sample (``raster``) the point p on the low-poly surface and its
interpolated frame (T, B, N as the shader builds it, ``tangents.fragment_frame``) are
computed, and a rule picks the high-res surface the texel shows: by default (``"cage"``)
the first face met from the front by a ray from the cage (``cage``: the LOD pushed out
along smoothed normals) inwards, the surface a viewer sees from outside; or
(``"nearest"``) the surface nearest to p along +N or -N within the cage distance. The
hit's interpolated shading normal is expressed in (T, B, N). :func:`bake_maps` runs the
phases, each in its own module:

1. validate the inputs and sizes (:func:`check_inputs`, :func:`check_resolution`);
2. trace rays from the samples to the high-res surface (``trace``: one pass, or three
   with guessed sides for the nearest surface; ``nearest`` for the searches,
   ``samples`` for one chunk);
3. recover the samples whose rays missed (``recover``: deeper and unbounded rays, the
   closest-point fallback, the nearest vertex);
4. shade the hits (``shade``: normals, height, AO, light, and the base colour of
   ``colour``: the same hits, no second trace), chunk by chunk with the trace;
5. fill the maps (``fill``: texel means, gutter dilation and pull-push, normalization);
6. flag the texels to distrust (``health``: inverted, fallback and miss texels).

Per-sample and per-texel values live in the columns a ``channels.ChannelLayout`` names.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.bake.cage import cage_directions
from meshlab_vis.bake.colour import ColourSource, sample_footprint
from meshlab_vis.bake.fill import fill_maps
from meshlab_vis.bake.health import health_counts, texel_flags
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.bake.raster import rasterize_uv
from meshlab_vis.bake.recover import recover_misses
from meshlab_vis.bake.samples import SampleBaker
from meshlab_vis.bake.shade import CornerData, ShadeOptions
from meshlab_vis.bake.trace import trace_samples
from meshlab_vis.defaults import BAKE, BAKE_RULE, BAKE_RULES, MAX_TEXTURE_RES, MIN_TEXTURE_RES
from meshlab_vis.errors import BakeError, MeshError, OptionError
from meshlab_vis.geometry import ray_kernels
from meshlab_vis.geometry.normals import face_normals, vertex_normals
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.io.images import quantize
from meshlab_vis.io.srgb import encode_rgba
from meshlab_vis.mesh import Mesh
from meshlab_vis.progress import Progress, silent
from meshlab_vis.render.light import Light

#: Bytes per texel sample the baker holds at its peak (positions, frames, hits).
BYTES_PER_SAMPLE = 120


@dataclass(frozen=True, eq=False)
class BakeResult:
    """Baked maps, all indexed ``[y, x]`` with y growing with v, shape (res, res[, 3]).

    normal_ts : tangent-space unit normals; normal_os : object-space unit normals (None
    unless baked with ``object_space=True``);
    height : signed distance from the low surface to the high surface along N (model
    units, positive outward; gutter filled); ao : ambient occlusion in [0, 1] (1 =
    unoccluded) or None; light : direct irradiance factor cos(theta) * visibility in
    [0, 1] or None; basecolor : the high surface's colour, linear RGB (res, res, 3), or
    RGBA (res, res, 4) when the source has alpha below 1 anywhere, or None (encode it
    with ``io.srgb.encode_rgba`` to write it); coverage : fraction of each texel's
    samples inside a chart; miss : texels with at least one sample whose rays missed;
    flags : (res, res) uint8 bits of ``health.FLAG_NAMES`` (inverted, turned, fallback,
    miss texels). ``stats`` holds timings, ray counts, miss counts and ``health``
    (``health.health_counts``).
    """

    normal_ts: np.ndarray
    normal_os: np.ndarray | None
    height: np.ndarray
    coverage: np.ndarray
    miss: np.ndarray
    ao: np.ndarray | None = None
    light: np.ndarray | None = None
    flags: np.ndarray | None = None
    basecolor: np.ndarray | None = None
    stats: dict = field(default_factory=dict)

    # The encoded maps, made once: the views, the figures and every file written read these
    # (a 2048² map costs about 0.2 s to encode).
    @cached_property
    def normal_texels(self) -> np.ndarray:
        """``normal_ts`` as the normal-map image: (res, res, 3) uint8, rgb = n / 2 + 1/2
        (OpenGL +Y), indexed ``[y, x]`` like the maps."""
        return quantize(encode_normals(self.normal_ts))

    @cached_property
    def basecolor_texels(self) -> np.ndarray | None:
        """``basecolor`` as the base-colour image: (res, res, 3 or 4) uint8 sRGB-encoded
        (alpha as is), indexed ``[y, x]``; None when no base colour was baked."""
        return None if self.basecolor is None else quantize(encode_rgba(self.basecolor))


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


def check_rule(rule: str) -> None:
    """Refuse a bake rule that is not one of ``defaults.BAKE_RULES`` (OptionError)."""
    if rule not in BAKE_RULES:
        raise OptionError(f"--bake-rule {rule!r}: choose one of {', '.join(BAKE_RULES)}")


def check_inputs(low: Mesh, cage: float, ao_rays: int) -> None:
    """Refuse a low mesh without UVs, normals or tangents (MeshError), a cage distance
    that is not positive and finite, and AO ray counts outside 0..1024 (OptionError)."""
    if not low.has_uv or low.tangents is None or low.N is None:
        raise MeshError("the low-poly mesh needs UVs, normals and tangents before baking")
    if not np.isfinite(cage) or cage <= 0:
        raise OptionError(f"cage distance must be positive, got {cage}")
    if ao_rays < 0 or ao_rays > 1024:
        raise OptionError(f"AO rays per texel must be between 0 and 1024, got {ao_rays}")


def check_overlap(hit: np.ndarray, cage: float) -> None:
    """Refuse a bake where more than ``BAKE.max_miss_fraction`` of the samples' rays
    (hit (k,) bool) found no surface within the ``cage``: the meshes do not overlap."""
    miss_fraction = 1.0 - hit.mean()
    if miss_fraction > BAKE.max_miss_fraction:
        raise BakeError(
            f"{100 * miss_fraction:.0f}% of the bake rays found no high-res surface within the "
            f"cage ({cage:.4g}): the meshes do not overlap; check that LOW is a simplification "
            "of HIGH in the same coordinates, or enlarge the cage"
        )


def bake_maps(
    high: Mesh,
    low: Mesh,
    *,
    res: int = 2048,
    samples: int = 4,
    cage: float,
    ao_rays: int = 0,
    ao_distance: float | None = None,
    light: Light | None = None,
    object_space: bool = True,
    basecolor: bool = False,
    scene: RayScene | None = None,
    progress: Progress | None = None,
    seed: int = 0,
    rule: str = BAKE_RULE.rule,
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
    light : Light, optional
        Bake a light map of this light's direct irradiance with shadow rays.
    object_space : bool
        Also bake the object-space normal map (``normal_os``; None otherwise).
    basecolor : bool
        Also bake the high surface's colour (``bake.colour``: material factor x texture x
        vertex colour) from the same hits; plain white where ``high`` has no colour.
    scene : RayScene, optional
        A prebuilt acceleration structure over ``high`` (reused across bakes).
    rule : str
        Which surface a texel shows: ``"cage"`` (the first front face from the cage
        inwards) or ``"nearest"`` (the nearest along +-N); see the module text.

    Raises
    ------
    MeshError
        ``low`` lacks UVs, normals or tangents.
    BakeError
        More than ``BAKE.max_miss_fraction`` of the rays miss: the meshes do not overlap.
    """
    progress = progress or silent()
    check_resolution(res, samples)
    check_inputs(low, cage, ao_rays)
    check_rule(rule)
    diag = high.bbox_diagonal()
    options = ShadeOptions(
        ao_rays=int(np.ceil(ao_rays / samples)) if ao_rays else 0,
        ao_distance=float(ao_distance if ao_distance is not None else BAKE.ao_distance_rel * diag),
        light=light,
        eps=1e-5 * diag,
        seed=seed,
        object_space=object_space,
        basecolor=basecolor,
    )
    stats: dict = {"res": res, "samples": samples, "cage": float(cage), "rule": rule}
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
    colour = ColourSource(high) if basecolor else None
    footprint = sample_footprint(low, res, samples) if basecolor else None
    baker = SampleBaker(CornerData(low, high, high_n, colour, footprint), scene, options,
                        cage=cage_directions(low.V, low.F) if rule == "cage" else None,
                        # (the compiled search reads Embree's normals instead)
                        face_n=face_normals(high.V, high.F, unit=False).astype(np.float32)
                        if rule == "cage" and scene.handle is None else None)
    # While the BVH builds; the ray kernels need Embree's library visible (a handle).
    if scene.handle is not None:
        ray_kernels.warm_up()
    kernels.warm_up()
    stats["prepare_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    progress.update(0.3, "building the ray-tracing structure")
    scene.wait()
    stats["build_wait_s"] = time.perf_counter() - t0
    stats["build_s"] = scene.build_s

    progress.update(0.35, f"tracing {uvs.face.size:,} samples")
    rays_before = scene.rays_cast
    traced = trace_samples(baker, uvs, cage, progress)
    stats.update(traced.stats)
    channels, hit = traced.channels, traced.hit
    check_overlap(hit, cage)
    found_first = hit.copy()
    stats.update(recover_misses(baker, uvs, channels, hit, cage, traced.items, high.V, high_n))
    stats["rays"] = int(scene.rays_cast - rays_before)
    stats["rays_per_s"] = stats["rays"] / max(stats["trace_s"], 1e-9)

    t0 = time.perf_counter()
    progress.update(0.85, "filling gutters")
    maps = fill_maps(uvs, channels, options.layout)
    miss = np.zeros(res * res, bool)
    miss[uvs.texel[~hit]] = True
    flags = texel_flags(uvs, maps.normal_ts, maps.covered, traced.turned, hit & ~found_first, ~hit)
    stats["fill_s"] = time.perf_counter() - t0

    stats.update(
        samples_total=int(uvs.face.size),
        miss_samples=int((~hit).sum()),
        miss_texels=int(miss.sum()),
        covered_texels=int(maps.covered.sum()),
        coverage=float(maps.covered.mean()),
        time_s=time.perf_counter() - t_start,
        health=health_counts(flags, maps.covered),
    )
    return BakeResult(
        normal_ts=maps.normal_ts,
        normal_os=maps.normal_os,
        height=maps.height,
        coverage=maps.coverage,
        miss=miss.reshape(res, res),
        ao=maps.ao,
        light=maps.light,
        flags=flags,
        basecolor=None if maps.basecolor is None else maps.basecolor[..., :4 if colour.has_alpha else 3],
        stats=stats,
    )
