"""How far an LOD lies from the surface it stands for, and moving its vertices closer.

A :class:`SurfaceReference` holds what every candidate LOD is measured against: points
on the dense surface (its vertices, subsampled) and an AABB over a surface to project the
LOD's own samples onto (the dense mesh when it is small, else an intermediate mesh that
lies well within the LOD's error of it). :meth:`SurfaceReference.estimate` gives both
sides of the Hausdorff distance in a fraction of a second, so the simplifier can try
several candidates and keep the closest.

:func:`fit_vertices` then moves the LOD's vertices (connectivity fixed) to minimise the
squared distances of both sides: each dense point pulls the LOD point closest to it, each
LOD sample is pulled to its closest dense point, both expressed through barycentric
weights of the LOD's vertices, with a Laplacian term that keeps the displacement smooth
(the continuous step of Hoppe et al.'s mesh optimization). Residuals are reweighted
towards the largest (a step towards the maximum distance, not just the mean), and a
step that flips a face or makes the estimate worse is not taken.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.mesh import face_areas


@dataclass(frozen=True)
class Estimate:
    """Sampled symmetric Hausdorff distance (model units): ``max`` and ``mean`` over both
    sides' samples."""

    max: float
    mean: float


def barycentric(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Barycentric coordinates (k, 3) of points ``P`` (k, 3) on triangles ``A B C`` (k, 3
    each), clipped to the triangle (``P`` are closest points, so on it up to round-off)."""
    v0, v1, v2 = B - A, C - A, P - A
    d00 = np.einsum("ij,ij->i", v0, v0)
    d01 = np.einsum("ij,ij->i", v0, v1)
    d11 = np.einsum("ij,ij->i", v1, v1)
    d20 = np.einsum("ij,ij->i", v2, v0)
    d21 = np.einsum("ij,ij->i", v2, v1)
    den = d00 * d11 - d01 * d01
    den = np.where(np.abs(den) > 1e-300, den, 1.0)
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    b = np.clip(np.column_stack([1.0 - v - w, v, w]), 0.0, 1.0)
    return b / np.maximum(b.sum(axis=1, keepdims=True), 1e-300)


def surface_samples(V: np.ndarray, F: np.ndarray, count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Area-uniform samples on a mesh: face index (count,) int and barycentrics (count, 3)."""
    rng = np.random.default_rng(seed)
    areas = face_areas(V, F)
    total = areas.sum()
    p = areas / total if total > 0 else None
    faces = rng.choice(F.shape[0], size=count, p=p)
    r1, r2 = rng.random(count), rng.random(count)
    s = np.sqrt(r1)
    return faces, np.column_stack([1 - s, s * (1 - r2), s * r2])


class SurfaceReference:
    """What LODs of one dense mesh are measured against.

    Parameters
    ----------
    points : (k, 3) float
        Points on the dense surface (its vertices or a subsample of them).
    V, F : (n, 3) float, (m, 3) int
        The surface LOD samples are projected onto: the dense mesh, or a finer stand-in.
    low_samples : int
        Samples per LOD for its side of the distance.
    pooling : float
        Weight of the dense side's mean against the LOD side's in the pooled mean: the
        ratio of the two sides' sample counts in ``distance.hausdorff``, so the estimate
        ranks candidates as that measure does.
    """

    def __init__(self, points: np.ndarray, V: np.ndarray, F: np.ndarray, *, low_samples: int = 20_000,
                 pooling: float = 1.0):
        import igl

        self.points = np.ascontiguousarray(points, np.float64)
        self.V = np.ascontiguousarray(V, np.float64)
        self.F = np.ascontiguousarray(F, np.int64)
        self.low_samples = int(low_samples)
        self.pooling = float(pooling)
        self._tree = igl.AABB()
        self._tree.init(self.V, self.F)

    def project(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Closest points on the reference surface to ``Q`` (k, 3): distances (k,), points (k, 3)."""
        d2, _, C = self._tree.squared_distance(self.V, self.F, np.ascontiguousarray(Q, np.float64))
        return np.sqrt(np.maximum(d2, 0.0)), C

    def sides(self, V: np.ndarray, F: np.ndarray, low_samples: int | None = None):
        """Both sides' correspondences for the LOD ``(V, F)`` (``low_samples`` LOD samples,
        default ``self.low_samples``).

        Returns (dense side) distances (k,), LOD face (k,), barycentrics (k, 3) of the LOD
        point closest to each reference point; (LOD side) distances (s,), LOD face (s,),
        barycentrics (s, 3) of each LOD sample and its closest reference point (s, 3).
        """
        import igl

        d2, face, C = igl.point_mesh_squared_distance(self.points, V, F)
        bary = barycentric(C, V[F[face, 0]], V[F[face, 1]], V[F[face, 2]])
        s_face, s_bary = surface_samples(V, F, low_samples or self.low_samples)
        Q = np.einsum("kc,kcd->kd", s_bary, V[F[s_face]])
        d_low, target = self.project(Q)
        return (np.sqrt(np.maximum(d2, 0.0)), face, bary), (d_low, s_face, s_bary, target)

    def estimate(self, V: np.ndarray, F: np.ndarray, low_samples: int | None = None) -> Estimate:
        """Sampled symmetric Hausdorff distance of the LOD ``(V, F)``: the larger side's
        max, and both sides' means pooled by ``pooling``."""
        (d_high, _, _), (d_low, _, _, _) = self.sides(V, F, low_samples)
        mean = (self.pooling * d_high.mean() + d_low.mean()) / (self.pooling + 1.0)
        return Estimate(max=float(max(d_high.max(), d_low.max())), mean=float(mean))


def _flipped(V0: np.ndarray, V1: np.ndarray, F: np.ndarray) -> bool:
    """Whether any face turns by more than 90 degrees between ``V0`` and ``V1``."""
    def normals(V):
        return np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])

    return bool((np.einsum("ij,ij->i", normals(V0), normals(V1)) <= 0.0).any())


def fit_vertices(V: np.ndarray, F: np.ndarray, reference: SurfaceReference, *, iterations: int = 4,
                 smooth: float = 0.05, start: Estimate | None = None,
                 samples: int = 8_000) -> tuple[np.ndarray, Estimate]:
    """Move the LOD's vertices towards the reference surface (faces unchanged).

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    reference : SurfaceReference
    iterations : int
        Project-and-solve rounds. A round's step (or its half or quarter) is kept only if
        no face turns over and one of max and mean improves while the other holds (mean
        within 2%, max within 5%); the first round that cannot be kept ends the fit.
    smooth : float
        Weight of the displacement's graph Laplacian against the data terms (relative
        to the mean data weight per vertex).
    start : Estimate or None
        The estimate of ``V`` (at the reference's own sample count) if already known.
    samples : int
        LOD samples per round (at most the reference's): the rounds compare with each
        other at this count; the result is estimated once more at the reference's.

    Returns
    -------
    V : (n, 3) float
        The fitted positions (``V`` itself when no round helped).
    Estimate
        Its estimate.
    """
    import scipy.sparse as sp
    from scipy.sparse.linalg import spsolve

    n = V.shape[0]
    samples = min(samples, reference.low_samples)
    best_V, best = V, reference.estimate(V, F, samples)
    # Graph Laplacian of the LOD's edges (the displacement's smoothness).
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    adj = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    adj = ((adj + adj.T) > 0).astype(np.float64)
    L = sp.diags(np.asarray(adj.sum(axis=1)).ravel()) - adj
    for _ in range(iterations):
        (d_h, f_h, b_h), (d_l, f_l, b_l, target) = reference.sides(best_V, F, samples)
        scale = max(float(np.concatenate([d_h, d_l]).mean()), 1e-300)
        rows_face = np.concatenate([f_h, f_l])
        bary = np.concatenate([b_h, b_l])
        goal = np.concatenate([reference.points, target])
        # Each side weighs 1 in total; residuals far above the mean count more (IRLS
        # towards the maximum), bounded so one outlier cannot dominate.
        dist = np.concatenate([d_h, d_l])
        w = np.concatenate([np.full(len(d_h), 1.0 / len(d_h)), np.full(len(d_l), 1.0 / len(d_l))])
        w = w * np.minimum(1.0 + (dist / scale) ** 2, 100.0)
        k = len(rows_face)
        A = sp.csr_matrix((bary.ravel(), (np.repeat(np.arange(k), 3), F[rows_face].ravel())), shape=(k, n))
        AtW = A.T.multiply(w[None, :]).tocsr()
        data = AtW @ A
        lam = smooth * float(data.diagonal().mean())
        M = (data + lam * (L.T @ L) + 1e-12 * lam * sp.eye(n)).tocsc()
        # Solve for the displacement so the Laplacian acts on it, not on the shape.
        rhs = AtW @ (goal - A @ best_V)
        D = np.column_stack([spsolve(M, rhs[:, c]) for c in range(3)])
        if not np.isfinite(D).all():
            break
        taken = False
        for step in (1.0, 0.5, 0.25):
            trial = best_V + step * D
            if _flipped(best_V, trial, F):
                continue
            est = reference.estimate(trial, F, samples)
            # A round is kept when one side of the trade improves and the other holds.
            if (est.mean <= best.mean and est.max <= 1.05 * best.max) or \
                    (est.max <= best.max and est.mean <= 1.02 * best.mean):
                best_V, best, taken = trial, est, True
                break
        if not taken:
            break
    if best_V is V:
        return V, start or reference.estimate(V, F)
    return best_V, reference.estimate(best_V, F)
