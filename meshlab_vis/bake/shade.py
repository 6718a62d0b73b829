"""Shading of traced texel samples: normals, height, ambient occlusion and light.

At each sample the low-poly surface gives the point p and the shader's frame (T, B, N)
(``tangents.fragment_frame``); at the high-res hit found from there the high mesh's
interpolated shading normal is expressed in (T, B, N): the exact inverse of the shader's
decode ``n = x T + y B + z N``. AO and light rays start at the hit. The results go to the
columns a :class:`~meshlab_vis.bake.channels.ChannelLayout` names.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.bake.channels import ChannelLayout
from meshlab_vis.bake.colour import ColourSource, log2_footprint
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.geometry.tangents import fragment_frame, perpendicular_frame
from meshlab_vis.mesh import Mesh
from meshlab_vis.render.light import Light


#: The colour output and low faces of a shading pass without colour: no rows.
_NO_COLOUR, _NO_FACE = np.zeros((0, 4), np.float32), np.zeros(0, np.int32)


class CornerData:
    """Per-corner float32 arrays: the low mesh's positions, normals and tangents in one
    (m, 3, 10) array and the high mesh's vertex normals per face corner (M, 3, 3), each
    gathered once per sample; with ``colour``, the high mesh's surface colour
    (:class:`~meshlab_vis.bake.colour.ColourSource`) and the world area one sample of
    each low face stands for (``footprint`` (m,), from ``bake.colour.sample_footprint``).

    Parameters
    ----------
    low : Mesh
        With vertex normals ``N`` and per-corner ``tangents``.
    high : Mesh
    high_n : (n, 3) float
        The high mesh's vertex normals.
    """

    def __init__(self, low: Mesh, high: Mesh, high_n: np.ndarray, colour: ColourSource | None = None,
                 footprint: np.ndarray | None = None):
        self.W = np.concatenate([low.V[low.F], low.N[low.F], low.tangents], axis=2).astype(np.float32)
        self.high_corner_N = np.take(high_n.astype(np.float32), high.F, axis=0)
        self.high_F = high.F
        self.colour = colour
        self.log_footprint = log2_footprint(footprint) if colour is not None else np.zeros(1, np.float32)
        self._source = colour.arrays if colour is not None else kernels.empty_colour_source()

    def _interpolate(self, face: np.ndarray, bary: np.ndarray):
        """Interpolated position (k, 3), normal (k, 3) and tangent (k, 4), float32."""
        k = face.shape[0]
        p, n, t4 = np.empty((k, 3), np.float32), np.empty((k, 3), np.float32), np.empty((k, 4), np.float32)
        kernels.interpolate(self.W, face, np.ascontiguousarray(bary, np.float32), p, n, t4)
        return p, n, t4

    def shade(self, face, u, v, T, B, N, ts: np.ndarray, low_face: np.ndarray | None = None,
              colour: np.ndarray | None = None) -> np.ndarray:
        """Unit interpolated normals of the high mesh at hits (face, u, v), (k, 3)
        (face -1, no hit, gives face 0's); writes their tangent-space form into ts
        (k, 3) and, with ``colour`` (k, 4) (a colour source needed), the linear RGBA
        there of samples on the low faces ``low_face`` (k,), in the same pass."""
        nh = np.empty((face.shape[0], 3), np.float32)
        if colour is None:
            colour, low_face = _NO_COLOUR, _NO_FACE if low_face is None else low_face
        kernels.shade_hits(self.high_corner_N, face, u, v, T, B, N, nh, ts, low_face, self.log_footprint,
                           self._source, colour)
        return nh

    def colours(self, low_face, face, u, v, out: np.ndarray) -> None:
        """Linear RGBA of the high surface at hits (face, u, v) of samples on the low
        faces ``low_face`` (k,), written into ``out`` (k, 4)."""
        self.colour.lookup_at(face, u, v, low_face, self.log_footprint, out)

    def points_normals(self, face, bary):
        """Interpolated positions and (unnormalized) normals of the low mesh at samples
        (face (k,), barycentrics (k, 3)), (k, 3) each."""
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
        """The shader's frame T, B, N at samples, (k, 3) each."""
        return self.sample(face, bary)[1:]


def cosine_directions(n: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` stratified cosine-weighted directions about each unit normal.

    n : (k, 3). Returns (k, count, 3) unit vectors in the hemisphere of ``n``.
    """
    k = n.shape[0]
    strata = (np.arange(count) + rng.random((k, count))) / count
    r1, r2 = strata, rng.random((k, count))
    r = np.sqrt(r1)
    local = np.stack([r * np.cos(2 * np.pi * r2), r * np.sin(2 * np.pi * r2), np.sqrt(1.0 - r1)], axis=-1)
    a, b = perpendicular_frame(n)
    return (local[..., 0:1] * a[:, None] + local[..., 1:2] * b[:, None] + local[..., 2:3] * n[:, None]).astype(np.float32)


def ambient_occlusion(scene: RayScene, q, nh, rays: int, distance: float, eps: float, rng) -> np.ndarray:
    """Unoccluded fraction of ``rays`` cosine-weighted rays of length ``distance`` from
    the points q (k, 3) about unit normals nh (k, 3), started ``eps`` off the surface;
    (k,) in [0, 1]."""
    dirs = cosine_directions(nh, rays, rng).reshape(-1, 3)
    origins = np.repeat(q + eps * nh, rays, axis=0)
    blocked = scene.occluded_serial(origins, dirs, distance)
    return 1.0 - blocked.reshape(-1, rays).mean(axis=1)


def direct_light(scene: RayScene, q, nh, light: Light, eps: float, rng) -> np.ndarray:
    """Direct irradiance factor cos(theta) * visibility at points q (k, 3) with unit
    normals nh (k, 3), averaged over points spread on a sphere light's surface; (k,)."""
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
class ShadeOptions:
    """What to bake per sample besides normals and height: ``ao_rays`` occlusion rays of
    length ``ao_distance`` (0: no AO), a ``light`` (None: no light map), the ray offset
    ``eps`` off the surface (model units), the ``seed`` of the AO and light rays,
    whether to keep the object-space normal and whether to bake the base colour."""

    ao_rays: int = 0
    ao_distance: float = 0.0
    light: Light | None = None
    eps: float = 1e-5
    seed: int = 0
    object_space: bool = True
    basecolor: bool = False

    @property
    def layout(self) -> ChannelLayout:
        """The channels these options bake."""
        return ChannelLayout.for_bake(object_space=self.object_space, ao=bool(self.ao_rays),
                                      light=self.light is not None, basecolor=self.basecolor)

    @property
    def needs_hit_points(self) -> bool:
        """Whether rays start at the hits (AO or light)."""
        return bool(self.ao_rays) or self.light is not None


def shade_hits(corner: CornerData, scene: RayScene, options: ShadeOptions, hits, frames, dist: np.ndarray,
               q: np.ndarray | None, chunk_id: int, out: np.ndarray, low_face: np.ndarray | None = None) -> None:
    """Write the channels of one chunk of samples into ``out`` (k, layout width) float32.

    hits : (face, u, v) of the high-res hit per sample (face -1: none); frames : the
    samples' (T, B, N), (k, 3) each; dist : (k,) signed distance along N; q : (k, 3)
    hit points (needed for AO and light only); low_face : (k,) the samples' low faces
    (needed for the base colour only). AO and light rays are seeded by
    (``options.seed``, ``chunk_id``).
    """
    layout = options.layout
    face, u, v = hits
    T, B, N = frames
    colour = out[:, layout.slice("basecolor")] if "basecolor" in layout else None
    nh = corner.shade(face, u, v, T, B, N, out[:, layout.slice("normal_ts")], low_face, colour)
    out[:, layout.column("height")] = dist
    if "normal_os" in layout:
        out[:, layout.slice("normal_os")] = nh
    if options.needs_hit_points:
        rng = np.random.default_rng([options.seed, chunk_id])
        if "ao" in layout:
            out[:, layout.column("ao")] = ambient_occlusion(scene, q, nh, options.ao_rays, options.ao_distance,
                                                            options.eps, rng)
        if "light" in layout:
            out[:, layout.column("light")] = direct_light(scene, q, nh, options.light, options.eps, rng)
