"""The bake's cage: the LOD's surface pushed out along smoothed normals.

Every LOD vertex moves out by the cage distance along its smoothed normal: the
area-weighted mean of the face normals around its position, as the LOD's own vertex
normals are made (vertices split by UV seams or hard edges are welded first, so the
cage does not tear where the LOD's shading normals do), then averaged
``BAKE_RULE.cage_smoothing`` more times over its neighbours (0 by default: see the
knob). A texel sample at barycentrics b of a LOD face has its
cage point at p + c sum(b_i d_i) and its rear cage point at p - c sum(b_i d_i); the
cage rule's ray runs from the first to the second (``nearest.first_front_hit``).
Adjacent faces share their corners' directions, so their rays leave no gap.
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.defaults import BAKE_RULE
from meshlab_vis.geometry.normals import face_normals
from meshlab_vis.io.weld import weld_map


def cage_directions(V: np.ndarray, F: np.ndarray, smoothing: int = BAKE_RULE.cage_smoothing) -> np.ndarray:
    """Unit cage directions per face corner of the LOD, (m, 3, 3) float32.

    V : (n, 3) float, F : (m, 3) int. Corners at one position share one direction:
    the area-weighted normal there, then ``smoothing`` rounds of averaging with the
    positions it shares an edge with.
    """
    keep, weld = weld_map(np.asarray(V, np.float64))
    n_pos = int(keep.size)
    WF = weld[F]
    # Area weights, not angle weights: the rays then run along the LOD's shading normal
    # wherever it is smooth (pymeshlab's cow at 500 faces: 0.016% inverted texels
    # against 0.18% with angle weights; its bunny 0% against 0.019%).
    fn = face_normals(V, F, unit=False)
    d = np.column_stack([np.bincount(WF.ravel(), weights=np.repeat(fn[:, a], 3), minlength=n_pos)
                         for a in range(3)])
    d = _unit(d)
    if smoothing > 0:
        # Each position with itself and its edge neighbours (an edge shared by two
        # faces counts twice: a sum over the faces around the position).
        a = WF.ravel()
        b = WF[:, [1, 2, 0]].ravel()
        for _ in range(smoothing):
            s = d.copy()
            for axis in range(3):
                s[:, axis] += np.bincount(a, weights=d[b, axis], minlength=n_pos)
                s[:, axis] += np.bincount(b, weights=d[a, axis], minlength=n_pos)
            d = _unit(s)
    return np.ascontiguousarray(d[WF], np.float32)


def _unit(d: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(d, axis=1, keepdims=True)
    return np.divide(d, length, out=np.tile([0.0, 0.0, 1.0], (d.shape[0], 1)), where=length > 0)


def cage_rays(directions: np.ndarray, face: np.ndarray, bary: np.ndarray, p: np.ndarray,
              cage: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cage rule's rays of texel samples: origins o (k, 3) on the cage, directions d
    (k, 3) (-sum(b_i d_i), not unit) and lengths tfar (k,) (2 cage, in units of |d|:
    the ray ends on the rear cage), float32.

    directions : (m, 3, 3) from :func:`cage_directions`; face (k,), bary (k, 3) the
    samples on the LOD and p (k, 3) their points; cage the distance (model units).
    """
    k = face.shape[0]
    o, d = np.empty((k, 3), np.float32), np.empty((k, 3), np.float32)
    kernels.cage_rays(directions, face, np.ascontiguousarray(bary, np.float32), p, np.float32(cage), o, d)
    return o, d, np.full(k, 2.0 * cage, np.float32)
