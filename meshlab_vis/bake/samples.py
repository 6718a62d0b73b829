"""One chunk of texel samples baked: their frames, the high-res surface, its shading.

Every pass of the baker (the guessed passes of :mod:`~meshlab_vis.bake.trace`, the
retries and the closest-point fallback of :mod:`~meshlab_vis.bake.recover`) bakes
chunks of samples through :meth:`SampleBaker.bake`, on worker threads.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.bake.cage import cage_rays
from meshlab_vis.bake.nearest import first_front_hit, nearest_any_direction, nearest_surface
from meshlab_vis.bake.shade import CornerData, ShadeOptions, shade_hits
from meshlab_vis.geometry.rays import RayScene


@dataclass(frozen=True)
class SampleBaker:
    """What baking a sample needs: the meshes' per-corner data, the ray scene over the
    high mesh and the shading options (which give the channel layout); for the cage
    rule the cage's directions per LOD corner (m, 3, 3) float32
    (``cage.cage_directions``; None: the nearest-surface rule) and, where the scene has
    no Embree handle, the high mesh's face normals (M, 3) float32 (which faces a ray
    meets from the front: ``nearest.first_front_hit``)."""

    corner: CornerData
    scene: RayScene
    options: ShadeOptions
    cage: np.ndarray | None = None
    face_n: np.ndarray | None = None

    @property
    def rule(self) -> str:
        """"cage" or "nearest" (``defaults.BakeRuleDefaults.rule``)."""
        return "nearest" if self.cage is None else "cage"

    def bake(self, face: np.ndarray, bary: np.ndarray, reach: float, chunk_id: int = 0,
             side: np.ndarray | None = None, closest: bool = False, clock: list | None = None,
             out: np.ndarray | None = None, hit_out: np.ndarray | None = None,
             turned_out: np.ndarray | None = None):
        """Trace and shade one chunk of samples (face (k,), barycentrics (k, 3) in the
        low mesh).

        Under the cage rule (``cage`` given) with a finite ``reach`` (the cage
        distance), the first front face along the ray from the cage inwards wins
        (``nearest.first_front_hit``); otherwise the nearest hit along +N or -N within
        ``reach`` (``nearest.nearest_surface``, ``side`` its guess); with ``closest`` the
        nearest hit of rays in all directions (``nearest.nearest_any_direction``: the
        closest-point fallback). ``clock`` gets this thread's CPU seconds for (frames,
        rays, shading) appended. ``out`` and ``hit_out`` (views of the caller's arrays)
        receive the results if given; ``turned_out`` (k,) bool, if given, where the
        cage ray's hit face turns more than 90 degrees from the LOD's N (False under
        the other rules: a surface found from p need not be the one a viewer sees).

        Returns the samples' channels (k, ``options.layout.width``) float32 and hit
        flags (k,) bool.
        """
        c0 = time.thread_time()
        p, T, B, N = self.corner.sample(face, bary)
        c1 = time.thread_time()
        by_cage = not closest and self.cage is not None and np.isfinite(reach)
        if by_cage:
            o, d, tfar = cage_rays(self.cage, face, bary, p, reach)
            hits, ng = first_front_hit(self.scene, self.face_n, o, d, tfar)
            hface, u, v = hits.face, hits.u, hits.v
            q, dist = np.empty_like(p), np.empty(p.shape[0], np.float32)
            bent = np.empty(p.shape[0], bool) if turned_out is None else turned_out
            kernels.cage_hits(o, d, hits.t, hface, p, N, ng, q, dist, bent)
        elif not closest:
            near = nearest_surface(self.scene, p, N, reach, side)
            hface, u, v, dist = near.face, near.u, near.v, near.dist
            q = p + dist[:, None] * N if self.options.needs_hit_points else None
        else:
            hits, q = nearest_any_direction(self.scene, p)
            hface, u, v = hits.face, hits.u, hits.v
            dist = np.einsum("ki,ki->k", q - p, N).astype(np.float32)
        hit = np.greater_equal(hface, 0, out=hit_out)
        if turned_out is not None and not by_cage:
            # Only the cage rule tells (``cage_hits`` wrote it): a surface found from p
            # need not be the one a viewer outside sees.
            turned_out[:] = False
        c2 = time.thread_time()
        out = np.empty((p.shape[0], self.options.layout.width), np.float32) if out is None else out
        shade_hits(self.corner, self.scene, self.options, (hface, u, v), (T, B, N), dist, q, chunk_id, out,
                   low_face=face)
        if clock is not None:
            clock.append((c1 - c0, c2 - c1, time.thread_time() - c2))
        return out, hit
