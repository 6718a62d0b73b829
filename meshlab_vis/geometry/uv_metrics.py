"""Distortion and layout metrics of a UV parametrization (pure functions).

Per-face quantities come from the Jacobian of the map from texture space to the surface
(Sander et al. 2001, "Texture mapping progressive meshes"): its singular values
``Gamma >= gamma`` are the largest and smallest length a unit texture vector gets on the
surface. Every stretch is normalized by the global scale ``sqrt(sum A_uv / sum A_3d)`` so
that 1.0 is ideal (an isometry up to one uniform scale) whatever the atlas size:

- L2 stretch ``sqrt((Gamma^2 + gamma^2) / 2)``, over the mesh the area-weighted RMS;
- L-infinity stretch ``Gamma``;
- angle distortion ``Gamma / gamma`` (1 for a conformal map);
- area distortion ``max(s, 1 / s)`` with ``s = Gamma gamma`` after the global scale;
- folds: faces inverted inside their chart, or collapsed (and, separately, clockwise faces);
- overlap area: texture area covered twice or more (rasterized);
- utilization: UV area over atlas area (the unit square);
- seam length: 3D length of the mesh edges cut in UV;
- texel density spread: ratio of the 95th to the 5th percentile of texels per unit length.

Faces of zero 3D area carry no weight. Percentiles and means are area-weighted (3D).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from meshlab_vis.geometry.uv_raster import coverage
from meshlab_vis.mesh import Mesh, face_areas


def signed_uv_areas(UV: np.ndarray, FUV: np.ndarray) -> np.ndarray:
    """Signed UV triangle areas, (m,) float; positive for counter-clockwise."""
    a, b, c = UV[FUV[:, 0]], UV[FUV[:, 1]], UV[FUV[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _jacobian(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray) -> tuple[np.ndarray, ...]:
    """Partial derivatives ``dP/ds``, ``dP/dt`` of the texture-to-surface map per face,
    (m, 3) each (zero where the UV triangle is collapsed), and whether it is not, (m,)."""
    p = V[F]  # (m, 3, 3)
    s, t = UV[FUV][..., 0], UV[FUV][..., 1]
    area2 = (s[:, 1] - s[:, 0]) * (t[:, 2] - t[:, 0]) - (s[:, 2] - s[:, 0]) * (t[:, 1] - t[:, 0])
    good = area2 != 0
    denom = np.where(good, area2, 1.0)[:, None]
    Ss = (p[:, 0] * (t[:, 1] - t[:, 2])[:, None] + p[:, 1] * (t[:, 2] - t[:, 0])[:, None]
          + p[:, 2] * (t[:, 0] - t[:, 1])[:, None]) / denom
    St = (p[:, 0] * (s[:, 2] - s[:, 1])[:, None] + p[:, 1] * (s[:, 0] - s[:, 2])[:, None]
          + p[:, 2] * (s[:, 1] - s[:, 0])[:, None]) / denom
    return Ss, St, good


def singular_values(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray) -> np.ndarray:
    """Singular values ``(Gamma, gamma)`` of the texture-to-surface Jacobian, (m, 2) float.

    Faces with a collapsed UV triangle get ``inf``; a folded face uses its absolute area
    (the fold itself is reported by :func:`folded_faces`).
    """
    Ss, St, good = _jacobian(V, F, UV, FUV)
    a = np.einsum("ij,ij->i", Ss, Ss)
    b = np.einsum("ij,ij->i", Ss, St)
    c = np.einsum("ij,ij->i", St, St)
    root = np.sqrt((a - c) ** 2 + 4.0 * b * b)
    big = np.sqrt(0.5 * (a + c + root))
    small = np.sqrt(np.maximum(0.5 * (a + c - root), 0.0))
    out = np.column_stack([big, small])
    out[~good] = np.inf
    return out


def global_scale(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray) -> float:
    """``sqrt(sum |A_uv| / sum A_3d)``: multiplies every stretch so 1.0 is ideal."""
    a3 = face_areas(V, F).sum()
    a2 = np.abs(signed_uv_areas(UV, FUV)).sum()
    return float(np.sqrt(a2 / a3)) if a3 > 0 else 0.0


def face_distortion(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray) -> dict[str, np.ndarray]:
    """Per-face normalized distortion, each (m,) float (1.0 ideal, inf where collapsed).

    Keys: ``l2_stretch``, ``linf_stretch``, ``angle``, ``area``.
    """
    sv = singular_values(V, F, UV, FUV) * global_scale(V, F, UV, FUV)
    big, small = sv[:, 0], sv[:, 1]
    finite = np.isfinite(big)
    l2 = np.sqrt(0.5 * (big**2 + small**2))
    angle = np.full(big.shape, np.inf)
    ok = finite & (small > 0)
    angle[ok] = big[ok] / small[ok]
    s = big * small
    area = np.full(big.shape, np.inf)
    area[ok] = np.maximum(s[ok], 1.0 / s[ok])
    return {"l2_stretch": l2, "linf_stretch": big, "angle": angle, "area": area}


def weighted_percentile(values: np.ndarray, weights: np.ndarray, q: float) -> float:
    """Weighted ``q``-th percentile (0..100) of ``values`` (inverted CDF, no interpolation)."""
    order = np.argsort(values)
    cdf = np.cumsum(weights[order])
    if cdf.size == 0 or cdf[-1] <= 0:
        return float("nan")
    i = int(np.searchsorted(cdf, q / 100.0 * cdf[-1], side="left"))
    return float(values[order][min(i, values.size - 1)])


def _aggregate(values: np.ndarray, weights: np.ndarray) -> dict[str, float]:
    """Area-weighted mean, p95 and max over faces with weight and a finite value."""
    keep = (weights > 0) & np.isfinite(values)
    v, w = values[keep], weights[keep]
    if v.size == 0:
        return {"mean": float("nan"), "p95": float("nan"), "max": float("nan")}
    return {
        "mean": float(np.sum(v * w) / np.sum(w)),
        "p95": weighted_percentile(v, w, 95.0),
        "max": float(v.max()),
    }


def l2_stretch(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray) -> float:
    """Sander's normalized L2 stretch of the whole mesh: area-weighted RMS of the per-face
    L2 stretch (1.0 ideal; inf if any face of non-zero area is collapsed in UV)."""
    return float(chart_l2_stretch(V, F, UV, FUV, np.zeros(F.shape[0], dtype=np.int64), 1)[0])


def chart_l2_stretch(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray,
                     chart: np.ndarray, n_charts: int, areas: np.ndarray | None = None) -> np.ndarray:
    """:func:`l2_stretch` of each chart on its own (normalized by its own scale), (k,)
    float (nan for a chart without area); ``areas`` the 3D face areas where the caller
    has them.

    A face's squared L2 stretch is half the trace of its metric, ``(Gamma^2 + gamma^2) / 2
    = (|dP/ds|^2 + |dP/dt|^2) / 2``, so no singular values are needed.
    """
    w = face_areas(V, F) if areas is None else areas
    Ss, St, good = _jacobian(V, F, UV, FUV)
    keep = w > 0
    ok = keep & good
    half_trace = 0.5 * (np.einsum("ij,ij->i", Ss[ok], Ss[ok]) + np.einsum("ij,ij->i", St[ok], St[ok]))
    weight = np.bincount(chart[keep], w[keep], minlength=n_charts)
    moment = np.bincount(chart[ok], w[ok] * half_trace, minlength=n_charts)
    a2 = np.bincount(chart, np.abs(signed_uv_areas(UV, FUV)), minlength=n_charts)
    a3 = np.bincount(chart, w, minlength=n_charts)
    out = np.full(n_charts, np.nan)
    has = weight > 0
    out[has] = np.sqrt(a2[has] / a3[has] * moment[has] / weight[has])
    out[np.bincount(chart[keep & ~good], minlength=n_charts) > 0] = np.inf
    return out


def uv_charts(FUV: np.ndarray) -> np.ndarray:
    """Chart id per face: faces sharing a UV edge (both UV corners) are in one chart,
    (m,) int64 labels 0..c-1."""
    import scipy.sparse as sp
    from scipy.sparse import csgraph

    m = FUV.shape[0]
    start, end = FUV.ravel(), np.roll(FUV, -1, axis=1).ravel()
    key = np.column_stack([np.minimum(start, end), np.maximum(start, end)])
    order = np.lexsort(key.T[::-1])
    same = np.all(key[order[1:]] == key[order[:-1]], axis=1)
    f1, f2 = order[:-1][same] // 3, order[1:][same] // 3
    graph = sp.coo_matrix((np.ones(f1.size), (f1, f2)), shape=(m, m))
    return csgraph.connected_components(graph, directed=False)[1].astype(np.int64)


def folded_faces(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray, *,
                 rel_tol: float = 1e-12) -> np.ndarray:
    """Faces of non-zero 3D area inverted inside their chart, or collapsed, (f,) int64.

    A chart (:func:`uv_charts`) takes the orientation of most of its UV area, so a
    mirrored chart is not a fold; a face turning the other way inside it is. Collapsed
    means an absolute UV area below ``rel_tol`` times the mean.
    """
    a2 = signed_uv_areas(UV, FUV)
    tol = rel_tol * np.abs(a2).mean() if a2.size else 0.0
    chart = uv_charts(FUV)
    sense = np.sign(np.bincount(chart, weights=a2))[chart]
    bad = (np.abs(a2) <= tol) | (np.sign(a2) != sense)
    return np.flatnonzero(bad & (face_areas(V, F) > 0))


def clockwise_faces(UV: np.ndarray, FUV: np.ndarray) -> np.ndarray:
    """Faces whose UV triangle runs clockwise, (f,) int64 (none in a consistently
    oriented atlas: a mirrored chart would shade with a flipped tangent frame)."""
    return np.flatnonzero(signed_uv_areas(UV, FUV) < 0)


def overlap_area(UV: np.ndarray, FUV: np.ndarray, resolution: int = 1024) -> float:
    """Texture area (unit square = 1) covered by two or more UV triangles, estimated on a
    ``resolution``^2 grid of texel centers (error about one texel row per overlap edge)."""
    count = coverage(UV * resolution, FUV, (resolution, resolution))
    return float((count >= 2).sum()) / resolution**2


def utilization(UV: np.ndarray, FUV: np.ndarray) -> float:
    """Total UV triangle area over the atlas area (the unit square)."""
    return float(np.abs(signed_uv_areas(UV, FUV)).sum())


def seam_edges(F: np.ndarray, FUV: np.ndarray) -> np.ndarray:
    """Mesh edges cut in UV, (s, 2) int64 sorted vertex pairs.

    An edge is a seam when its faces do not share both UV corners along it, or when more
    than two faces use it (a non-manifold edge is always cut). Boundary edges are not seams.
    """
    start, end = F.ravel(), np.roll(F, -1, axis=1).ravel()
    ustart, uend = FUV.ravel(), np.roll(FUV, -1, axis=1).ravel()
    flip = start > end
    lo, hi = np.where(flip, end, start), np.where(flip, start, end)
    ulo, uhi = np.where(flip, uend, ustart), np.where(flip, ustart, uend)
    keys = np.column_stack([lo, hi])
    _, edge, count = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    edge = edge.ravel()
    # A manifold edge is glued iff both half-edges carry the same UV pair.
    uv_key = np.column_stack([edge, ulo, uhi])
    distinct = np.unique(uv_key, axis=0)
    n_uv = np.bincount(distinct[:, 0], minlength=count.size)
    seam = (count >= 2) & ((n_uv > 1) | (count > 2))
    unique_keys = np.unique(keys, axis=0)
    return unique_keys[seam]


def seam_length(V: np.ndarray, F: np.ndarray, FUV: np.ndarray) -> float:
    """Total 3D length of the seam edges (model units)."""
    e = seam_edges(F, FUV)
    return float(np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1).sum())


def texel_density(V: np.ndarray, F: np.ndarray, UV: np.ndarray, FUV: np.ndarray,
                  resolution: int) -> np.ndarray:
    """Texels per model unit length on each face, (m,) float (0 for zero-area faces)."""
    a3 = face_areas(V, F)
    a2 = np.abs(signed_uv_areas(UV, FUV))
    out = np.zeros(a3.shape)
    np.sqrt(a2 / a3, out=out, where=a3 > 0)
    return resolution * out


def loop_self_intersects(points: np.ndarray, loop: np.ndarray) -> bool:
    """Whether a closed polyline crosses or touches itself (non-adjacent edges meet).

    Parameters
    ----------
    points : (k, 2) float
    loop : (b,) int
        Vertex order of the closed polyline.
    """
    loop = np.asarray(loop, dtype=np.int64)
    return bool(loops_self_intersect(points, loop, np.array([0, loop.size]))[0])


def loops_self_intersect(points: np.ndarray, loops: np.ndarray, start: np.ndarray) -> np.ndarray:
    """:func:`loop_self_intersects` of many closed polylines at once, (c,) bool.

    Parameters
    ----------
    points : (k, 2) float
    loops : (b,) int
        The polylines' vertex orders, one after another.
    start : (c + 1,) int
        Polyline ``i`` is ``loops[start[i]:start[i + 1]]``.
    """
    return _loops_cross(np.ascontiguousarray(points, dtype=np.float64),
                        np.ascontiguousarray(loops, dtype=np.int64),
                        np.ascontiguousarray(start, dtype=np.int64))


@njit(cache=True)
def _loops_cross(points, loops, start):  # pragma: no cover - compiled
    """Per polyline, whether two non-adjacent edges meet: a sweep over the edges sorted
    by their lowest x, testing the pairs whose x ranges overlap (then their y ranges,
    then the four orientations; collinear overlapping edges count as meeting)."""
    out = np.zeros(start.size - 1, np.bool_)
    for c in range(start.size - 1):
        n = start[c + 1] - start[c]
        if n < 4:
            continue
        ax = np.empty(n)
        ay = np.empty(n)
        bx = np.empty(n)
        by = np.empty(n)
        for i in range(n):
            p, q = loops[start[c] + i], loops[start[c] + (i + 1) % n]
            ax[i], ay[i], bx[i], by[i] = points[p, 0], points[p, 1], points[q, 0], points[q, 1]
        lo = np.minimum(ax, bx)
        order = np.argsort(lo)
        found = False
        for s in range(n):
            i = order[s]
            hi_x = max(ax[i], bx[i])
            lo_y, hi_y = min(ay[i], by[i]), max(ay[i], by[i])
            for t in range(s + 1, n):
                j = order[t]
                if lo[j] > hi_x:
                    break
                d = abs(i - j)
                if d == 1 or d == n - 1:
                    continue  # neighbours share a vertex
                if min(ay[j], by[j]) > hi_y or max(ay[j], by[j]) < lo_y:
                    continue
                d1 = (bx[i] - ax[i]) * (ay[j] - ay[i]) - (by[i] - ay[i]) * (ax[j] - ax[i])
                d2 = (bx[i] - ax[i]) * (by[j] - ay[i]) - (by[i] - ay[i]) * (bx[j] - ax[i])
                d3 = (bx[j] - ax[j]) * (ay[i] - ay[j]) - (by[j] - ay[j]) * (ax[i] - ax[j])
                d4 = (bx[j] - ax[j]) * (by[i] - ay[j]) - (by[j] - ay[j]) * (bx[i] - ax[j])
                if d1 * d2 <= 0.0 and d3 * d4 <= 0.0:
                    found = True
                    break
            if found:
                break
        out[c] = found
    return out


def uv_report(mesh: Mesh, *, resolution: int = 1024, chart: np.ndarray | None = None) -> dict:
    """All metrics of a mesh with UVs as a JSON-ready dict.

    Parameters
    ----------
    mesh : Mesh
        Must have ``UV`` and ``FUV``.
    resolution : int
        Texture resolution for texel density and the overlap raster.
    chart : (m,) int, optional
        Chart id per face; adds ``charts``.
    """
    V, F, UV, FUV = mesh.V, mesh.F, mesh.UV, mesh.FUV
    w = face_areas(V, F)
    dist = face_distortion(V, F, UV, FUV)
    density = texel_density(V, F, UV, FUV, resolution)
    lo = weighted_percentile(density, w, 5.0)
    hi = weighted_percentile(density, w, 95.0)
    report = {
        "faces": int(F.shape[0]),
        "l2_stretch": l2_stretch(V, F, UV, FUV),
        "l2_stretch_faces": _aggregate(dist["l2_stretch"], w),
        "linf_stretch": _aggregate(dist["linf_stretch"], w),
        "angle_distortion": _aggregate(dist["angle"], w),
        "area_distortion": _aggregate(dist["area"], w),
        "folded_faces": int(folded_faces(V, F, UV, FUV).size),
        "clockwise_faces": int(clockwise_faces(UV, FUV).size),
        "overlap_area": overlap_area(UV, FUV, resolution),
        "utilization": utilization(UV, FUV),
        "seam_length": seam_length(V, F, FUV),
        "texel_density_mean": float(np.sum(density * w) / np.sum(w)) if w.sum() > 0 else 0.0,
        "texel_density_spread": float(hi / lo) if lo > 0 else float("inf"),
        "uv_in_unit_square": bool(UV.size == 0 or (UV.min() >= 0.0 and UV.max() <= 1.0)),
    }
    if chart is not None:
        report["charts"] = int(np.unique(chart).size)
    return report
