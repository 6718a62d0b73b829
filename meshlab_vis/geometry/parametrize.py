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
  :func:`lscm_charts` solves the pinned LSCM of many disks at once for atlases of many
  charts (small ones as dense systems in one compiled pass, mid-sized ones as one
  block-diagonal sparse system, large ones with libigl).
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
from meshlab_vis.geometry.uv_metrics import signed_uv_areas
from meshlab_vis.mesh import face_areas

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
    loop = np.asarray(loop, dtype=np.int64)
    a, b = _farthest_pairs(np.ascontiguousarray(V, dtype=np.float64), loop, np.array([0, loop.size]))
    return int(a[0]), int(b[0])


@njit(cache=True)
def _farthest_pairs(V, loops, start):  # pragma: no cover - compiled
    """:func:`farthest_boundary_pair` of every loop ``loops[start[i]:start[i + 1]]``:
    the loop positions ``(a (k,), b (k,))`` (the first farthest on ties)."""
    k = start.size - 1
    first = np.zeros(k, np.int64)
    second = np.zeros(k, np.int64)
    for c in range(k):
        for sweep in range(2):
            origin = V[loops[start[c] + (0 if sweep == 0 else first[c])]]
            best, at = -1.0, 0
            for i in range(start[c + 1] - start[c]):
                d = V[loops[start[c] + i]] - origin
                dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
                if dd > best:
                    best, at = dd, i
            if sweep == 0:
                first[c] = at
            else:
                second[c] = at
    return first, second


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
    loop = np.asarray(loop, dtype=np.int64)
    pinned, bc = _two_pins_of(np.ascontiguousarray(V, dtype=np.float64), loop, np.array([0, loop.size]))
    return pinned, bc


def _two_pins_of(V: np.ndarray, loops: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`two_pins` of every loop ``loops[start[i]:start[i + 1]]`` (vertex ids of one
    ``V``): pins (2k,) and their UVs (2k, 2), two per loop in order."""
    a, b = _farthest_pairs(V, loops, start)
    pinned = np.column_stack([loops[start[:-1] + a], loops[start[:-1] + b]]).ravel()
    d = np.linalg.norm(V[pinned[1::2]] - V[pinned[::2]], axis=1)
    bc = np.zeros((pinned.size, 2))
    bc[1::2, 0] = d
    return pinned, bc


def _conformal_energy(V: np.ndarray, F: np.ndarray) -> sp.csc_matrix:
    """Quadratic form of the LSCM energy on ``[u; v]`` stacked, (2n, 2n) sparse PSD:
    Dirichlet energy minus twice the signed area."""
    # The energy of _lscm_triplets, from libigl's matrices: assembled from those triplets
    # its entries differ in the last bits (the cotangents are computed otherwise), which
    # moves the spectral maps by about 1e-12 relative and can turn a small chart whose
    # minimum-area rectangle is a near tie, so a packed layout would change.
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
    signed = signed_uv_areas(uv, F)
    if signed.sum() < 0:
        uv = uv * np.array([1.0, -1.0])
        signed = -signed
    total = signed.sum()
    if total > 0:
        uv = uv * np.sqrt(face_areas(V, F).sum() / total)
    return uv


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
    iterations = ATLAS.slim_iterations if iterations is None else iterations
    uv = np.array(uv0, dtype=np.float64)
    steps = slim_steps(V, F, uv0, energy=energy)
    for _ in range(iterations):
        uv = next(steps)
    return uv


def slim_steps(V: np.ndarray, F: np.ndarray, uv0: np.ndarray, *, energy: str = "symmetric_dirichlet"):
    """SLIM (see :func:`slim`) one iteration at a time: an endless iterator of the map
    after each iteration, (n, 2) float each (k steps give exactly ``slim`` with k
    iterations), so a caller can stop as soon as a map is good enough.

    Raises
    ------
    OptionError
        Unknown energy (at once).
    MeshError
        ``uv0`` is not flip-free (at once).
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
    if (signed_uv_areas(uv0, F) <= 0).any():
        raise MeshError("SLIM needs a flip-free start map; start from a uniform harmonic map")
    data = igl.slim_precompute(
        np.asfortranarray(V), np.asfortranarray(F, dtype=np.int32), np.asfortranarray(uv0),
        kinds[energy], np.zeros(0, np.int32), np.zeros((0, 2), order="F"), 0.0,
    )

    def iterate():
        while True:
            yield np.ascontiguousarray(igl.slim_solve(data, 1), dtype=np.float64)

    return iterate()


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
        if (signed_uv_areas(start, F) <= 0).any():
            start = harmonic(V, F, weights="uniform")
        return slim(V, F, start)
    raise OptionError(f"unknown unfolding method {method!r}; use one of {', '.join(UNFOLD_METHODS)}")


def lscm_charts(charts: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> list[np.ndarray | None]:
    """:func:`lscm` (two pins, :func:`two_pins`) of many disks at once.

    Disks of at most ``ATLAS.lscm_dense_vertices`` vertices are solved each as a dense
    system, all in one compiled pass; up to ``ATLAS.lscm_batch_vertices`` together as one
    block-diagonal sparse system (one SuperLU factorization: per call, libigl costs more
    than such a solve); larger ones one by one with libigl (it factors them faster).
    All three minimize the same energy (:func:`_lscm_triplets`).

    Parameters
    ----------
    charts : list of (V (n, 3) float, F (m, 3) int, loop (b,) int)
        Each disk and its boundary loop (:func:`boundary_loop`).

    Returns
    -------
    list of (n, 2) float, or None where a disk's system is singular (or its input is
    unusable: a degenerate triangle makes it non-finite).
    """
    out: list[np.ndarray | None] = [None] * len(charts)
    sizes = np.array([V.shape[0] for V, _, _ in charts], dtype=np.int64)
    dense = np.flatnonzero(sizes <= ATLAS.lscm_dense_vertices)
    block = np.flatnonzero((sizes > ATLAS.lscm_dense_vertices) & (sizes <= ATLAS.lscm_batch_vertices))
    for j in np.flatnonzero(sizes > ATLAS.lscm_batch_vertices):
        out[j] = _finite(solved_or_none(lambda: lscm(charts[j][0], charts[j][1])))
    for group, solve in ((dense, _lscm_dense), (block, _lscm_block)):
        if group.size == 0:
            continue
        V, F, pins, pin_uv, boundary, v0, f0, e0 = _stack_disks([charts[j] for j in group])
        rows, cols, vals = _lscm_triplets(V, F, boundary)
        uv = solved_or_none(lambda: solve(rows, cols, vals, V.shape[0], pins, pin_uv, v0, f0, e0))
        if uv is None:  # some disk's system is singular: solve them one by one
            uv = np.concatenate([_nan_if_none(solved_or_none(lambda: lscm(charts[j][0], charts[j][1])),
                                              charts[j][0].shape[0]) for j in group])
        for j, part in zip(group, np.split(uv, v0[1:-1])):
            out[j] = _finite(part)
    return out


_SINGULAR = (RuntimeError, ValueError, np.linalg.LinAlgError, FloatingPointError, MeshError)


def solved_or_none(fn):
    """``fn()`` (an unfolding or solve), or None where the system is singular or the
    input unusable."""
    try:
        return fn()
    except _SINGULAR:
        return None


def _finite(uv: np.ndarray | None) -> np.ndarray | None:
    return uv if uv is not None and np.isfinite(uv).all() else None


def _nan_if_none(uv: np.ndarray | None, n: int) -> np.ndarray:
    return np.full((n, 2), np.nan) if uv is None else uv


def _stack_disks(charts):
    """Disks ``(V, F, loop)`` as one mesh: ``V, F``, two pins per disk with their UVs,
    the boundary edges in the faces' direction, and the offsets of every disk's
    vertices, faces and boundary edges, (k + 1,) each."""
    nv = np.array([V.shape[0] for V, _, _ in charts], dtype=np.int64)
    nf = np.array([F.shape[0] for _, F, _ in charts], dtype=np.int64)
    nb = np.array([loop.size for _, _, loop in charts], dtype=np.int64)
    v0, f0, e0 = (np.concatenate([[0], np.cumsum(c)]) for c in (nv, nf, nb))
    V = np.concatenate([V for V, _, _ in charts]).astype(np.float64)
    F = np.concatenate([F for _, F, _ in charts]).astype(np.int64) + np.repeat(v0[:-1], nf)[:, None]
    loops = np.concatenate([loop for _, _, loop in charts]).astype(np.int64) + np.repeat(v0[:-1], nb)
    pins, pin_uv = _two_pins_of(V, loops, e0)
    after = np.arange(1, loops.size + 1)
    after[e0[1:] - 1] = e0[:-1]  # each loop's last vertex is followed by its first
    return V, F, pins, pin_uv, np.column_stack([loops, loops[after]]), v0, f0, e0


def _pinned(n: int, pins: np.ndarray, pin_uv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unknowns of ``[u; v]`` (2n): the fixed values ``x`` (zero where free), which are
    free, and each free one's index among the free."""
    fixed = np.concatenate([pins, pins + n])
    x = np.zeros(2 * n)
    x[fixed] = np.concatenate([pin_uv[:, 0], pin_uv[:, 1]])
    free = np.ones(2 * n, bool)
    free[fixed] = False
    index = np.full(2 * n, -1, dtype=np.int64)
    index[free] = np.arange(int(free.sum()))
    return x, free, index


def _lscm_block(rows, cols, vals, n, pins, pin_uv, v0, f0, e0) -> np.ndarray:
    """Solve the LSCM energy (triplets on ``[u; v]``) of disks stacked in one mesh with
    pinned unknowns moved to the right-hand side, as one sparse system, (n, 2)."""
    x, free, index = _pinned(n, pins, pin_uv)
    both = free[rows] & free[cols]
    m = int(free.sum())
    Q = sp.csc_matrix((vals[both], (index[rows[both]], index[cols[both]])), shape=(m, m))
    moved = free[rows] & ~free[cols]
    rhs = -np.bincount(index[rows[moved]], vals[moved] * x[cols[moved]], minlength=m)
    lu = spla.splu(Q, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
    x[free] = lu.solve(rhs)
    return np.column_stack([x[:n], x[n:]])


def _lscm_dense(rows, cols, vals, n, pins, pin_uv, v0, f0, e0) -> np.ndarray:
    """As :func:`_lscm_block`, each disk a dense system of its own (NaN rows where one
    is singular), (n, 2)."""
    x, free, index = _pinned(n, pins, pin_uv)
    return _solve_dense_disks(rows, cols, vals, n, x, free, v0, f0, e0)


@njit(cache=True, error_model="numpy")  # a degenerate triangle gives inf weights, not an exception
def _lscm_triplets(V, F, boundary):  # pragma: no cover - compiled
    """The LSCM energy ``Q = [[-L, 0], [0, -L]] - 2 A`` on ``[u; v]`` stacked (2n), as
    ``(rows, cols, vals)`` (duplicates add up): -L from the cotangent weights (the corner
    opposite an edge gives it half its cotangent), ``x^T A x`` the signed area of the
    boundary polygons. Face ``f``'s 24 entries come at ``24 f``, boundary edge ``e``'s 4
    at ``24 m + 4 e``."""
    n, m, b = V.shape[0], F.shape[0], boundary.shape[0]
    rows = np.empty(24 * m + 4 * b, np.int64)
    cols = np.empty_like(rows)
    vals = np.empty(rows.size)
    t = 0
    for f in range(m):
        for k in range(3):
            o, a, c = F[f, k], F[f, (k + 1) % 3], F[f, (k + 2) % 3]
            e1 = V[a] - V[o]
            e2 = V[c] - V[o]
            cx = e1[1] * e2[2] - e1[2] * e2[1]
            cy = e1[2] * e2[0] - e1[0] * e2[2]
            cz = e1[0] * e2[1] - e1[1] * e2[0]
            w = 0.5 * (e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]) / np.sqrt(cx * cx + cy * cy + cz * cz)
            for off in (0, n):
                for r, s, val in ((a, c, -w), (c, a, -w), (a, a, w), (c, c, w)):
                    rows[t], cols[t], vals[t] = r + off, s + off, val
                    t += 1
    for e in range(b):
        i, j = boundary[e, 0], boundary[e, 1]
        for r, s, val in ((i, j + n, -0.5), (j + n, i, -0.5), (i + n, j, 0.5), (j, i + n, 0.5)):
            rows[t], cols[t], vals[t] = r, s, val
            t += 1
    return rows, cols, vals


@njit(cache=True)
def _solve_dense_disks(rows, cols, vals, n, x, free, v0, f0, e0):  # pragma: no cover - compiled
    """Per disk: gather its triplets (faces then boundary edges, as
    :func:`_lscm_triplets` orders them) into a dense matrix on its free unknowns, move
    the fixed ones to the right-hand side and solve; NaN where the system is singular."""
    m = f0[-1]
    out = np.empty((n, 2))
    for c in range(v0.size - 1):
        lo, nv = v0[c], v0[c + 1] - v0[c]
        # Local unknown of every global one of this disk (u then v), -1 where fixed.
        local = np.full(2 * nv, -1, np.int64)
        k = 0
        for i in range(2 * nv):
            g = lo + i if i < nv else n + lo + i - nv
            if free[g]:
                local[i] = k
                k += 1
        Q = np.zeros((k, k))
        rhs = np.zeros(k)
        for part in range(2):
            t0 = 24 * f0[c] if part == 0 else 24 * m + 4 * e0[c]
            t1 = 24 * f0[c + 1] if part == 0 else 24 * m + 4 * e0[c + 1]
            for t in range(t0, t1):
                r, s = rows[t], cols[t]
                lr = local[r - lo] if r < n else local[nv + r - n - lo]
                ls = local[s - lo] if s < n else local[nv + s - n - lo]
                if lr < 0:
                    continue
                if ls < 0:
                    rhs[lr] -= vals[t] * x[s]
                else:
                    Q[lr, ls] += vals[t]
        ok = np.isfinite(Q).all() and np.isfinite(rhs).all()
        y = np.full(k, np.nan)
        if ok:
            try:
                y = np.linalg.solve(Q, rhs)
            except Exception:
                y = np.full(k, np.nan)
        for i in range(2 * nv):
            g = lo + i if i < nv else n + lo + i - nv
            val = x[g] if local[i] < 0 else y[local[i]]
            if i < nv:
                out[lo + i, 0] = val
            else:
                out[lo + i - nv, 1] = val
    return out
