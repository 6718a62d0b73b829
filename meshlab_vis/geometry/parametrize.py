"""Disk unfoldings: map a triangulated topological disk to the plane.

Every function takes one chart, ``V (n, 3)`` and ``F (m, 3)`` with every vertex used and
exactly one boundary loop, and returns ``uv (n, 2)`` in model units (an isometric
unfolding keeps lengths). libigl does the solves:

- :func:`harmonic`: boundary pinned to a circle or a square by arc length, interior the
  solution of a Laplace equation with cotangent or uniform (Tutte) weights. Uniform weights
  on a convex boundary are provably flip-free; cotangent weights are closer to conformal.
- :func:`lscm`: least-squares conformal map (Levy et al. 2002) with two pinned boundary
  vertices, or with the whole boundary free (the spectral variant of Mullen et al. 2008:
  the minimizer of the conformal energy under a boundary-norm constraint);
  :func:`lscm_charts` solves the pinned LSCM of many disks in one block-diagonal system
  (assembled here, one SuperLU factorization) for atlases of many small charts.
- :func:`slim`: scalable locally injective maps (Rabinovich et al. 2017) minimizing the
  symmetric Dirichlet energy from a flip-free start; it keeps the map flip-free and drives
  it toward an isometry (the lowest stretch).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit

from meshlab_vis.defaults import ATLAS
from meshlab_vis.errors import MeshError, OptionError

#: Names accepted by :func:`unfold`.
UNFOLD_METHODS = (
    "lscm",
    "lscm-free",
    "harmonic",
    "harmonic-uniform",
    "harmonic-square",
    "slim",
    "pymeshlab-lscm",
    "pymeshlab-harmonic",
)


def boundary_loop(F: np.ndarray) -> np.ndarray:
    """The longest boundary loop of a manifold triangle mesh, (b,) int64 vertex ids, in
    the direction of the faces' boundary half-edges (a counter-clockwise plane curve then
    gives counter-clockwise triangles).

    Boundary half-edges are those whose reverse no face uses; the loop is their cycle
    with the most edges, walked from its first half-edge (a compiled walk).

    Raises
    ------
    MeshError
        The mesh has no boundary (a closed surface cannot be unfolded as one disk).
    """
    F = np.asarray(F, dtype=np.int64)
    a, b = F.ravel(), np.roll(F, -1, axis=1).ravel()
    n = int(F.max()) + 1 if F.size else 0
    open_ = _unpaired(a, b, n)
    if open_.sum() < 3:
        raise MeshError(
            f"the {F.shape[0]}-face patch has no boundary; cut a closed surface into charts "
            "(build_atlas) before unfolding it"
        )
    return _longest_cycle(a[open_], b[open_], n)


@njit(cache=True)
def _unpaired(a, b, n):  # pragma: no cover - compiled
    """Which half-edges ``a -> b`` have no reverse ``b -> a``, (h,) bool (half-edges
    bucketed by their start vertex)."""
    start = np.zeros(n + 1, np.int64)
    for i in range(a.size):
        start[a[i] + 1] += 1
    for v in range(n):
        start[v + 1] += start[v]
    fill = start[:-1].copy()
    head = np.empty(a.size, np.int64)
    for i in range(a.size):
        head[fill[a[i]]] = b[i]
        fill[a[i]] += 1
    out = np.ones(a.size, np.bool_)
    for i in range(a.size):
        for k in range(start[b[i]], start[b[i] + 1]):
            if head[k] == a[i]:
                out[i] = False
                break
    return out


@njit(cache=True)
def _longest_cycle(src, dst, n):  # pragma: no cover - compiled
    """The longest cycle of the half-edges ``src -> dst`` (one out-edge per vertex),
    walked from its first half-edge, (b,) int64."""
    nxt = np.full(n, -1, np.int64)
    for i in range(src.size):
        nxt[src[i]] = dst[i]
    seen = np.zeros(n, np.bool_)
    best, best_len = -1, 0
    for i in range(src.size):
        v = src[i]
        if seen[v]:
            continue
        length = 0
        while v >= 0 and not seen[v]:
            seen[v] = True
            length += 1
            v = nxt[v]
        if length > best_len:
            best, best_len = src[i], length
    out = np.empty(best_len, np.int64)
    v = best
    for i in range(best_len):
        out[i] = v
        v = nxt[v]
    return out


def _arc_length(V: np.ndarray, loop: np.ndarray) -> np.ndarray:
    """Cumulative boundary arc length at each loop vertex as a fraction of the perimeter,
    (b,) float in [0, 1) starting at 0."""
    seg = np.linalg.norm(V[np.roll(loop, -1)] - V[loop], axis=1)
    total = seg.sum()
    if not total > 0:
        raise MeshError("the patch boundary has zero length (all boundary vertices coincide)")
    return np.concatenate([[0.0], np.cumsum(seg)[:-1]]) / total


def _perimeter(V: np.ndarray, loop: np.ndarray) -> float:
    return float(np.linalg.norm(V[np.roll(loop, -1)] - V[loop], axis=1).sum())


def circle_boundary(V: np.ndarray, loop: np.ndarray) -> np.ndarray:
    """Boundary positions on a circle of the boundary's perimeter, by arc length, (b, 2).

    With the loop from :func:`boundary_loop` (the faces' direction) the map keeps the
    faces counter-clockwise.
    """
    t = 2.0 * np.pi * _arc_length(V, loop)
    radius = _perimeter(V, loop) / (2.0 * np.pi)
    return radius * np.column_stack([np.cos(t), np.sin(t)])


def square_boundary(V: np.ndarray, loop: np.ndarray) -> np.ndarray:
    """Boundary positions on a square of the boundary's perimeter, by arc length, (b, 2).

    Corners fall at quarters of the perimeter (counter-clockwise from (0, 0)).
    """
    s = 4.0 * _arc_length(V, loop)
    side = np.floor(s).astype(np.int64)
    f = s - side
    # Counter-clockwise walk: bottom (+x), right (+y), top (-x), left (-y).
    start = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    step = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    return (start[side] + f[:, None] * step[side]) * (_perimeter(V, loop) / 4.0)


def uniform_laplacian(F: np.ndarray, n: int) -> sp.csr_matrix:
    """Graph Laplacian with unit edge weights, (n, n) sparse, negative semi-definite
    (libigl's sign convention for ``cotmatrix``)."""
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    rows = np.concatenate([e[:, 0], e[:, 1]])
    cols = np.concatenate([e[:, 1], e[:, 0]])
    A = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
    return (A - sp.diags(np.asarray(A.sum(axis=1)).ravel())).tocsr()


def _solve_dirichlet(L: sp.spmatrix, fixed: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Solve ``L x = 0`` on the free rows with ``x[fixed] = values``; (n, k)."""
    n = L.shape[0]
    free = np.ones(n, bool)
    free[fixed] = False
    L = L.tocsr()
    Lff = L[free][:, free].tocsc()
    rhs = -(L[free][:, fixed] @ values)
    x = np.empty((n, values.shape[1]))
    x[fixed] = values
    if free.any():
        # The Laplacian is symmetric: MMD on A^T + A keeps the fill of a 2D mesh low.
        lu = spla.splu(Lff, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
        x[free] = lu.solve(np.ascontiguousarray(rhs))
    return x


def harmonic(V: np.ndarray, F: np.ndarray, *, weights: str = "cotangent",
             boundary: str = "circle") -> np.ndarray:
    """Harmonic (Tutte / Floater-style) map of a disk with a fixed convex boundary.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    weights : {"cotangent", "uniform"}
        Laplacian edge weights. Uniform weights guarantee a flip-free map (Tutte's theorem).
    boundary : {"circle", "square"}
        Convex shape the boundary loop is mapped to, by arc length, with its perimeter
        equal to the boundary's length in 3D.

    Returns
    -------
    uv : (n, 2) float
    """
    loop = boundary_loop(F)
    if boundary == "circle":
        bc = circle_boundary(V, loop)
    elif boundary == "square":
        bc = square_boundary(V, loop)
    else:
        raise OptionError(f"harmonic boundary must be 'circle' or 'square', got {boundary!r}")
    if weights == "cotangent":
        import igl

        return np.asarray(igl.harmonic(V, F, loop, np.ascontiguousarray(bc), 1), dtype=np.float64)
    if weights == "uniform":
        return _solve_dirichlet(uniform_laplacian(F, V.shape[0]), loop, bc)
    raise OptionError(f"harmonic weights must be 'cotangent' or 'uniform', got {weights!r}")


def farthest_boundary_pair(V: np.ndarray, loop: np.ndarray) -> tuple[int, int]:
    """Two boundary vertices far apart (two sweeps of farthest point), as loop positions."""
    p = V[loop]
    a = int(np.argmax(np.linalg.norm(p - p[0], axis=1)))
    b = int(np.argmax(np.linalg.norm(p - p[a], axis=1)))
    return a, b


def lscm(V: np.ndarray, F: np.ndarray, *, pins: str = "two") -> np.ndarray:
    """Least-squares conformal map of a disk.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    pins : {"two", "free"}
        ``"two"``: the two boundary vertices farthest apart are pinned at their 3D
        distance (so the map is roughly to scale) and the rest of the boundary is free
        (natural boundary conditions). ``"free"``: nothing pinned; the conformal energy
        is minimized under a unit boundary norm (spectral conformal parametrization), which
        does not depend on a choice of pins.

    Returns
    -------
    uv : (n, 2) float
    """
    if pins == "free":
        return _spectral_conformal(V, F)
    if pins != "two":
        raise OptionError(f"LSCM pins must be 'two' or 'free', got {pins!r}")
    import igl

    pinned, bc = two_pins(V, boundary_loop(F))
    uv, _ = igl.lscm(V, F, pinned, bc)
    return np.asarray(uv, dtype=np.float64)


def two_pins(V: np.ndarray, loop: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """LSCM's two pinned vertices of a disk: the farthest pair of its boundary ``loop``
    (vertex indices in order), at (0, 0) and (d, 0), d their 3D distance (the map keeps
    the chart's scale).

    Returns
    -------
    pinned : (2,) int64 vertex indices
    bc : (2, 2) float, their UVs
    """
    a, b = farthest_boundary_pair(V, loop)
    d = float(np.linalg.norm(V[loop[b]] - V[loop[a]]))
    return np.array([loop[a], loop[b]], dtype=np.int64), np.array([[0.0, 0.0], [d, 0.0]])


def _conformal_energy(V: np.ndarray, F: np.ndarray) -> sp.csc_matrix:
    """Quadratic form of the LSCM energy on ``[u; v]`` stacked, (2n, 2n) sparse PSD:
    Dirichlet energy minus twice the signed area."""
    import igl

    L = igl.cotmatrix(V, F)
    A = igl.vector_area_matrix(F)
    return (-sp.block_diag([L, L]) - 2.0 * A).tocsc()


def _spectral_conformal(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Spectral conformal map: smallest non-trivial generalized eigenvector of the LSCM
    energy against the boundary mass, by inverse iteration (one factorization)."""
    n = V.shape[0]
    loop = boundary_loop(F)
    Q = _conformal_energy(V, F)
    mass = np.zeros(n)
    mass[loop] = 1.0
    B = np.concatenate([mass, mass])
    # Q is singular (translations have zero energy). Shifting by a multiple of B makes it
    # factorable and keeps the generalized eigenvectors exactly (eigenvalues move by it).
    shift = 1e-6 * abs(Q.diagonal()).mean()
    lu = spla.splu((Q + shift * sp.diags(B)).tocsc(), permc_spec="MMD_AT_PLUS_A")
    ones_u = np.concatenate([np.ones(n), np.zeros(n)])
    ones_v = np.concatenate([np.zeros(n), np.ones(n)])
    basis = np.column_stack([ones_u, ones_v])
    x = np.concatenate([V[:, 0], V[:, 1]]) - np.concatenate([V[:, 0], V[:, 1]]).mean()
    for _ in range(ATLAS.spectral_iterations):
        # B-orthogonal projection away from the translations, then normalize.
        coef = np.linalg.solve(basis.T @ (B[:, None] * basis), basis.T @ (B * x))
        x = x - basis @ coef
        x = x / np.sqrt(x @ (B * x))
        x = lu.solve(B * x)
    coef = np.linalg.solve(basis.T @ (B[:, None] * basis), basis.T @ (B * x))
    x = x - basis @ coef
    uv = np.column_stack([x[:n], x[n:]])
    return _orient_and_scale(V, F, uv)


def _orient_and_scale(V: np.ndarray, F: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Mirror a map that came out clockwise and scale it to the 3D area."""
    from meshlab_vis.mesh import face_areas

    signed = _signed_areas(uv, F)
    if signed.sum() < 0:
        uv = uv * np.array([1.0, -1.0])
        signed = -signed
    total = signed.sum()
    if total > 0:
        uv = uv * np.sqrt(face_areas(V, F).sum() / total)
    return uv


def _signed_areas(uv: np.ndarray, F: np.ndarray) -> np.ndarray:
    a, b, c = uv[F[:, 0]], uv[F[:, 1]], uv[F[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def slim(V: np.ndarray, F: np.ndarray, uv0: np.ndarray, *, iterations: int | None = None,
         energy: str = "symmetric_dirichlet") -> np.ndarray:
    """Refine a flip-free map with SLIM, the boundary free.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    uv0 : (n, 2) float
        Start map; must be flip-free (every triangle counter-clockwise), which SLIM keeps.
    iterations : int, optional
        Default ``ATLAS.slim_iterations``.
    energy : {"symmetric_dirichlet", "arap", "conformal", "log_arap"}

    Returns
    -------
    uv : (n, 2) float
    """
    import igl

    kinds = {
        "symmetric_dirichlet": igl.MappingEnergyType.SYMMETRIC_DIRICHLET,
        "arap": igl.MappingEnergyType.ARAP,
        "conformal": igl.MappingEnergyType.CONFORMAL,
        "log_arap": igl.MappingEnergyType.LOG_ARAP,
    }
    if energy not in kinds:
        raise OptionError(f"SLIM energy must be one of {sorted(kinds)}, got {energy!r}")
    if (_signed_areas(uv0, F) <= 0).any():
        raise MeshError("SLIM needs a flip-free start map; start from a uniform harmonic map")
    iterations = ATLAS.slim_iterations if iterations is None else iterations
    data = igl.slim_precompute(
        np.asfortranarray(V), np.asfortranarray(F, dtype=np.int32), np.asfortranarray(uv0),
        kinds[energy], np.zeros(0, np.int32), np.zeros((0, 2), order="F"), 0.0,
    )
    uv = igl.slim_solve(data, iterations)
    return np.ascontiguousarray(uv, dtype=np.float64)


def pymeshlab_unfold(V: np.ndarray, F: np.ndarray, method: str = "lscm") -> np.ndarray:
    """MeshLab's own disk parametrization, (n, 2) float, counter-clockwise.

    Parameters
    ----------
    method : {"lscm", "harmonic"}
        MeshLab's least-squares conformal map, or its harmonic map (cotangent weights,
        boundary on a circle).
    """
    import pymeshlab

    filters = {
        "lscm": "compute_texcoord_parametrization_least_squares_conformal_maps",
        "harmonic": "compute_texcoord_parametrization_harmonic",
    }
    if method not in filters:
        raise OptionError(f"pymeshlab unfolding must be one of {sorted(filters)}, got {method!r}")
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(V, F.astype(np.int32)))
    try:
        getattr(ms, filters[method])()
    except pymeshlab.PyMeshLabException as exc:
        raise MeshError(f"MeshLab's {method} failed on a {F.shape[0]}-face patch: {exc}") from None
    m = ms.current_mesh()
    if m.vertex_number() != V.shape[0]:
        raise MeshError("MeshLab changed the patch's vertices; use the libigl methods")
    return _orient_and_scale(V, F, np.asarray(m.vertex_tex_coord_matrix(), dtype=np.float64))


def unfold(V: np.ndarray, F: np.ndarray, method: str = "lscm") -> np.ndarray:
    """Unfold one disk with a named method (see ``UNFOLD_METHODS``), (n, 2) float.

    ``"slim"`` starts from LSCM when that is flip-free and from a uniform harmonic map
    (always flip-free) otherwise.
    """
    if method == "lscm":
        return lscm(V, F)
    if method == "lscm-free":
        return lscm(V, F, pins="free")
    if method == "harmonic":
        return harmonic(V, F)
    if method == "harmonic-uniform":
        return harmonic(V, F, weights="uniform")
    if method == "harmonic-square":
        return harmonic(V, F, boundary="square")
    if method.startswith("pymeshlab-"):
        return pymeshlab_unfold(V, F, method[len("pymeshlab-"):])
    if method == "slim":
        start = lscm(V, F)
        if (_signed_areas(start, F) <= 0).any():
            start = harmonic(V, F, weights="uniform")
        return slim(V, F, start)
    raise OptionError(f"unknown unfolding method {method!r}; use one of {', '.join(UNFOLD_METHODS)}")


def lscm_charts(V: np.ndarray, F: np.ndarray, pins: np.ndarray, pin_uv: np.ndarray,
                boundary: np.ndarray) -> np.ndarray:
    """Least-squares conformal maps of many disks at once: one sparse solve of the
    block-diagonal system (the minimizer of :func:`lscm`'s energy per disk).

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
        The disks as one mesh (no vertex shared between two of them).
    pins : (p,) int
        Pinned vertices (two per disk).
    pin_uv : (p, 2) float
    boundary : (e, 2) int
        Every disk's boundary edges in the faces' direction.

    Returns
    -------
    uv : (n, 2) float
    """
    n = V.shape[0]
    # Q = [[-L, 0], [0, -L]] - 2 A on (u, v) stacked as triplets: -L from the cotangent
    # weights (the corner opposite an edge gives it half its cotangent), x^T A x the
    # signed area of the boundary polygons.
    P = V[F]
    rows, cols, vals = [], [], []
    for k in range(3):
        a, b = F[:, (k + 1) % 3], F[:, (k + 2) % 3]
        e1, e2 = P[:, (k + 1) % 3] - P[:, k], P[:, (k + 2) % 3] - P[:, k]
        w = 0.5 * np.einsum("ij,ij->i", e1, e2) / np.linalg.norm(np.cross(e1, e2), axis=1)
        for off in (0, n):
            rows += [a + off, b + off, a + off, b + off]
            cols += [b + off, a + off, a + off, b + off]
            vals += [-w, -w, w, w]
    i, j = boundary[:, 0], boundary[:, 1]
    half = np.full(i.size, 0.5)
    rows += [i, j + n, i + n, j]
    cols += [j + n, i, j, i + n]
    vals += [-half, -half, half, half]
    rows, cols, vals = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    # Pinned unknowns move to the right-hand side; the rest is one sparse solve.
    fixed = np.concatenate([pins, pins + n])
    x = np.zeros(2 * n)
    x[fixed] = np.concatenate([pin_uv[:, 0], pin_uv[:, 1]])
    index = np.arange(2 * n)
    free = np.ones(2 * n, bool)
    free[fixed] = False
    index[free] = np.arange(free.sum())
    both = free[rows] & free[cols]
    m = int(free.sum())
    Q = sp.csc_matrix((vals[both], (index[rows[both]], index[cols[both]])), shape=(m, m))
    moved = free[rows] & ~free[cols]
    rhs = -np.bincount(index[rows[moved]], vals[moved] * x[cols[moved]], minlength=m)
    lu = spla.splu(Q, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
    x[free] = lu.solve(rhs)
    return np.column_stack([x[:n], x[n:]])
