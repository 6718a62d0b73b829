"""Charts: the face graph, segmentation into disk-like regions, and per-chart patches.

Two faces are neighbours in the face graph only across an edge that is manifold (exactly
two faces), consistently oriented (the two half-edges run opposite ways) and between two
faces of non-zero area. Non-manifold edges, orientation flips and degenerate faces thus
become seams by construction, and every chart grown over the graph is an orientable
manifold patch.

Segmentation is a geodesic Voronoi partition of the face graph with a crease-aware
metric (crossing a sharp dihedral angle costs more than walking a flat region), whose
seeds Lloyd iterations move to the chart centers: charts come out compact (good for
packing) with seams on creases (where they are least visible). Charts that fail a check
downstream are bisected with :func:`bisect`.
"""

from __future__ import annotations

from dataclasses import dataclass

import heapq

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse import csgraph

from meshlab_vis.geometry.normals import face_normals


@dataclass(frozen=True)
class FaceGraph:
    """Face adjacency across manifold, consistently oriented edges.

    Attributes
    ----------
    pairs : (e, 2) int64
        Adjacent faces ``(f, g)``.
    corners : (e, 2, 2) int64
        Corner ids (``3 * face + slot``) that the shared edge glues together:
        ``corners[k, 0] = (corner of f at a, corner of g at a)`` and ``corners[k, 1]`` the
        same at the other end ``b`` of the edge.
    weight : (e,) float
        Crease-aware length of the dual edge (model units, > 0).
    n_faces : int
    """

    pairs: np.ndarray
    corners: np.ndarray
    weight: np.ndarray
    n_faces: int

    def matrix(self, faces: np.ndarray | None = None) -> sp.csr_matrix:
        """Symmetric weighted adjacency, (m, m) or restricted to ``faces`` (sorted local
        numbering), as a sparse matrix for ``scipy.sparse.csgraph``."""
        pairs, weight, n = self.pairs, self.weight, self.n_faces
        if faces is not None:
            local = np.full(self.n_faces, -1, dtype=np.int64)
            local[faces] = np.arange(faces.size)
            lp = local[pairs]
            keep = (lp >= 0).all(axis=1)
            pairs, weight, n = lp[keep], weight[keep], faces.size
        indptr, indices, order = _pairs_csr(n, pairs[:, 0], pairs[:, 1])
        return sp.csr_matrix((np.concatenate([weight, weight])[order], indices, indptr), shape=(n, n))


def face_graph(V: np.ndarray, F: np.ndarray, usable: np.ndarray, *, crease_weight: float) -> FaceGraph:
    """Build the :class:`FaceGraph` of a mesh.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    usable : (m,) bool
        Faces that may join a chart (non-degenerate ones).
    crease_weight : float
        Dual-edge length multiplier per unit of ``1 - cos(dihedral)``.
    """
    m = F.shape[0]
    start = F.ravel()
    end = np.roll(F, -1, axis=1).ravel()
    lo, hi = np.minimum(start, end), np.maximum(start, end)
    order = np.lexsort((hi, lo))
    key_lo, key_hi = lo[order], hi[order]
    new = np.ones(order.size, bool)
    new[1:] = (key_lo[1:] != key_lo[:-1]) | (key_hi[1:] != key_hi[:-1])
    group_start = np.flatnonzero(new)
    counts = np.diff(np.append(group_start, order.size))
    two = group_start[counts == 2]
    c1, c2 = order[two], order[two + 1]
    f1, f2 = c1 // 3, c2 // 3
    ok = (start[c1] == end[c2]) & (end[c1] == start[c2]) & usable[f1] & usable[f2] & (f1 != f2)
    c1, c2, f1, f2 = c1[ok], c2[ok], f1[ok], f2[ok]
    nxt1 = 3 * f1 + (c1 % 3 + 1) % 3
    nxt2 = 3 * f2 + (c2 % 3 + 1) % 3
    # Half-edge c1 runs a -> b in f1, c2 runs b -> a in f2: the corner of f1 at a is c1,
    # of f2 at a is nxt2; at b they are nxt1 and c2.
    corners = np.stack([np.column_stack([c1, nxt2]), np.column_stack([nxt1, c2])], axis=1)
    centroid = V[F].mean(axis=1)
    mid = 0.5 * (V[start[c1]] + V[end[c1]])
    dual = np.linalg.norm(centroid[f1] - mid, axis=1) + np.linalg.norm(mid - centroid[f2], axis=1)
    n = face_normals(V, F)
    bend = 1.0 - np.einsum("ij,ij->i", n[f1], n[f2])
    scale = np.sqrt(np.mean(dual**2)) if dual.size else 1.0
    # Strictly positive weights: csgraph would read a zero-weight edge as no edge.
    weight = dual * (1.0 + crease_weight * bend) + 1e-9 * scale
    return FaceGraph(np.column_stack([f1, f2]), corners, weight, m)


@dataclass(frozen=True)
class Patch:
    """One chart as a stand-alone mesh with split seam vertices.

    Attributes
    ----------
    faces : (mc,) int64
        Global ids of the chart's faces (sorted).
    V : (k, 3) float
        Positions of the chart's UV vertices.
    F : (mc, 3) int64
        Local UV-vertex ids per corner.
    vertex : (k,) int64
        Global mesh vertex of each local UV vertex.
    is_disk : bool
        Connected, one boundary loop, genus 0 (Euler characteristic 1).
    """

    faces: np.ndarray
    V: np.ndarray
    F: np.ndarray
    vertex: np.ndarray
    is_disk: bool


def patch(V: np.ndarray, F: np.ndarray, graph: FaceGraph, faces: np.ndarray) -> Patch:
    """Cut the chart made of ``faces`` (sorted global ids) out of the mesh.

    Corners of one mesh vertex become one UV vertex where chart faces glue them through
    graph edges inside the chart; everywhere else (seams, non-manifold vertices) they stay
    apart, so the patch is a manifold surface.
    """
    mc = faces.size
    local = np.full(graph.n_faces, -1, dtype=np.int64)
    local[faces] = np.arange(mc)
    keep = (local[graph.pairs] >= 0).all(axis=1)
    glued = graph.corners[keep].reshape(-1, 2)
    glued = 3 * local[glued // 3] + glued % 3
    n_corners = 3 * mc
    label = _components(*_pairs_csr(n_corners, glued[:, 0], glued[:, 1])[:2], np.zeros(n_corners, np.int64))
    k = int(label.max()) + 1
    Fl = label.reshape(mc, 3)
    vertex = np.empty(k, dtype=np.int64)
    vertex[label] = F[faces].ravel()
    e = np.concatenate([Fl[:, [0, 1]], Fl[:, [1, 2]], Fl[:, [2, 0]]])
    n_edges = np.unique(np.minimum(e[:, 0], e[:, 1]) * k + np.maximum(e[:, 0], e[:, 1])).size
    lp = local[graph.pairs[keep]]
    n_face_parts = int(_components(*_pairs_csr(mc, lp[:, 0], lp[:, 1])[:2], np.zeros(mc, np.int64)).max()) + 1
    is_disk = n_face_parts == 1 and (k - n_edges + mc) == 1
    return Patch(faces, V[vertex], Fl, vertex, bool(is_disk))


def grow(adjacency: sp.csr_matrix, seeds: np.ndarray) -> np.ndarray:
    """Assign every node to its nearest seed along the graph, (n,) int64 seed index
    (-1 where no seed is reachable)."""
    return _dijkstra(*_csr(adjacency), np.asarray(seeds, dtype=np.int64), _NO_REGION(adjacency))[1]


def centers(adjacency: sp.csr_matrix, label: np.ndarray, k: int) -> np.ndarray:
    """Per region the node farthest from the region's border, (k,) int64.

    Border nodes have a neighbour in another region or fewer than the typical number of
    neighbours (they lie on a mesh boundary or a cut).
    """
    indptr, indices, weight = _csr(adjacency)
    label = np.asarray(label, dtype=np.int64)
    degree_all = np.diff(indptr)
    rows = np.repeat(np.arange(degree_all.size), degree_all)
    degree_in = np.bincount(rows[label[rows] == label[indices]], minlength=degree_all.size)
    full = degree_all.max() if degree_all.size else 0
    border = np.flatnonzero((degree_in < degree_all) | (degree_all < full))
    if border.size == 0:
        border = np.array([0])
    depth = _dijkstra(indptr, indices, weight, border, label)[0]
    depth[~np.isfinite(depth)] = 0.0
    # Deepest node per region: sort by (region, depth) and take each region's last.
    order = np.lexsort((depth, label))
    last = np.flatnonzero(np.diff(np.append(label[order], k + 1)) != 0)
    best = np.full(k, -1, dtype=np.int64)
    regions = label[order][last]
    ok = regions >= 0
    best[regions[ok]] = order[last][ok]
    return best


def lloyd(adjacency: sp.csr_matrix, seeds: np.ndarray, iterations: int) -> np.ndarray:
    """Geodesic Lloyd relaxation: grow regions, move seeds to their centers, repeat.
    Returns the region label of every node, (n,) int64."""
    label = grow(adjacency, seeds)
    for _ in range(iterations):
        moved = centers(adjacency, label, seeds.size)
        moved = np.where(moved >= 0, moved, seeds)
        if np.array_equal(moved, seeds):
            break
        seeds = moved
        label = grow(adjacency, seeds)
    return label


def farthest_seeds(adjacency: sp.csr_matrix, k: int, first: np.ndarray) -> np.ndarray:
    """``first`` seeds plus farthest-point samples up to ``k`` seeds, (k',) int64."""
    graph, region = _csr(adjacency), _NO_REGION(adjacency)
    seeds = list(np.asarray(first, dtype=np.int64))
    dist = _dijkstra(*graph, np.array(seeds, dtype=np.int64), region)[0]
    while len(seeds) < k:
        far = int(np.argmax(np.where(np.isfinite(dist), dist, -1.0)))
        if not dist[far] > 0:
            break
        seeds.append(far)
        dist = np.minimum(dist, _dijkstra(*graph, np.array([far]), region)[0])
    return np.array(seeds, dtype=np.int64)


def split_components(adjacency: sp.csr_matrix, label: np.ndarray) -> np.ndarray:
    """Relabel so that every region is edge-connected, (n,) int64 labels 0..r-1."""
    indptr, indices, _ = _csr(adjacency)
    return _components(indptr, indices, np.asarray(label, dtype=np.int64))


def neighbours(graph: FaceGraph) -> np.ndarray:
    """Face neighbours across graph edges, (m, 3) int64, -1 where an edge has none."""
    m = graph.n_faces
    f = np.concatenate([graph.pairs[:, 0], graph.pairs[:, 1]])
    g = np.concatenate([graph.pairs[:, 1], graph.pairs[:, 0]])
    order = np.argsort(f, kind="stable")
    f, g = f[order], g[order]
    degree = np.bincount(f, minlength=m)
    slot = np.arange(f.size) - (np.cumsum(degree) - degree)[f]
    out = np.full((m, 3), -1, dtype=np.int64)
    out[f, slot] = g
    return out


def smooth(neighbour: np.ndarray, label: np.ndarray, rounds: int) -> np.ndarray:
    """Straighten chart borders: a face that shares an edge with at most one face of its
    own chart but with two of another joins that one (a one-face spike becomes part of
    the chart it pokes into), ``rounds`` times or until nothing moves.

    Parameters
    ----------
    neighbour : (m, 3) int
        From :func:`neighbours`.
    label : (m,) int
        Chart per face; negative labels (faces outside the charts) never grow.

    Returns
    -------
    (m,) int64 labels; a chart may come out disconnected (see :func:`split_components`).
    """
    label = np.asarray(label, dtype=np.int64).copy()
    has = neighbour >= 0
    for _ in range(rounds):
        L = np.where(has, label[np.maximum(neighbour, 0)], -1)
        own = (L == label[:, None]).sum(axis=1)
        a, b, c = L[:, 0], L[:, 1], L[:, 2]
        pair = np.where((a == b) | (a == c), a, np.where(b == c, b, -1))
        move = (label >= 0) & (own <= 1) & (pair >= 0) & (pair != label)
        if not move.any():
            break
        label[move] = pair[move]
    return label


def segment(graph: FaceGraph, usable: np.ndarray, n_charts: int, *, iterations: int,
            smoothing: int = 0, neighbour: np.ndarray | None = None) -> np.ndarray:
    """Partition the usable faces into about ``n_charts`` compact connected charts.

    Every connected component of the face graph gets at least one chart. ``neighbour``
    is :func:`neighbours` of the graph where the caller has it (used for smoothing).

    Returns
    -------
    chart : (m,) int64
        Chart id per face, 0..c-1 for usable faces, -1 for the others.
    """
    A = graph.matrix()
    faces = np.flatnonzero(usable)
    A = A[faces][:, faces].tocsr()
    n_comp, comp = csgraph.connected_components(A, directed=False)
    first = np.unique(comp, return_index=True)[1]
    seeds = farthest_seeds(A, max(n_charts, n_comp), first)
    chart = np.full(graph.n_faces, -1, dtype=np.int64)
    chart[faces] = lloyd(A, seeds, iterations)
    if smoothing:
        chart = smooth(neighbours(graph) if neighbour is None else neighbour, chart, smoothing)
    chart[faces] = split_components(A, chart[faces])
    return chart


def bisect(graph: FaceGraph, faces: np.ndarray, *, iterations: int = 2, smoothing: int = 0,
           neighbour: np.ndarray | None = None) -> list[np.ndarray]:
    """Split a chart (sorted global face ids) into two or more connected parts.

    Seeds are two faces far apart (two farthest-point sweeps), relaxed by Lloyd steps;
    ``smoothing`` rounds of :func:`smooth` (with ``neighbour`` from :func:`neighbours`)
    straighten the cut. Returns the parts as sorted global face ids (each non-empty,
    together ``faces``).
    """
    if faces.size < 2:
        return [faces]
    A = graph.matrix(faces)
    csr, region = _csr(A), _NO_REGION(A)
    d0 = _dijkstra(*csr, np.array([0]), region)[0]
    if not np.isfinite(d0).all():  # already disconnected: its components are the parts
        label = _components(csr[0], csr[1], region)
    else:
        a = int(np.argmax(d0))
        b = int(np.argmax(_dijkstra(*csr, np.array([a]), region)[0]))
        if a == b:
            b = (a + 1) % faces.size
        label = lloyd(A, np.array([a, b]), iterations)
        if smoothing and neighbour is not None:
            local = np.full(graph.n_faces + 1, -1, dtype=np.int64)
            local[faces] = np.arange(faces.size)
            smoothed = smooth(local[neighbour[faces]], label, smoothing)
            if np.unique(smoothed).size > 1:  # smoothing may swallow a small part
                label = smoothed
        label = split_components(A, label)
    return [faces[label == r] for r in np.unique(label)]


# --------------------------------------------------------------------------- compiled loops
# Shortest paths and components on the small graphs of charts: scipy's csgraph validates
# and converts its input on every call, which costs more than the search itself here.


def _csr(adjacency: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(indptr, indices, weight)`` of a symmetric adjacency, int64 / float64."""
    return (adjacency.indptr.astype(np.int64), adjacency.indices.astype(np.int64),
            adjacency.data.astype(np.float64))


def _pairs_csr(n: int, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(indptr, indices, order)`` of the undirected graph on ``n`` nodes with edges
    ``a - b``: entry ``k`` is the edge ``order[k]`` of ``a - b`` followed by ``b - a``."""
    src = np.concatenate([a, b])
    dst = np.concatenate([b, a])
    order = np.argsort(src, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    return indptr, dst[order].astype(np.int64), order


def _NO_REGION(adjacency: sp.csr_matrix) -> np.ndarray:
    """One region holding every node (no edge is left out)."""
    return np.zeros(adjacency.shape[0], dtype=np.int64)


@njit(cache=True)
def _dijkstra(indptr, indices, weight, seeds, region):  # pragma: no cover - compiled
    """Distance to the nearest seed and its index in ``seeds``, ((n,) float, (n,) int64;
    inf and -1 where none is reachable), along edges between nodes of one region."""
    n = indptr.size - 1
    dist = np.full(n, np.inf)
    source = np.full(n, -1, np.int64)
    heap = [(0.0, np.int64(0)) for _ in range(0)]
    for i in range(seeds.size):
        s = seeds[i]
        if dist[s] > 0.0:
            dist[s] = 0.0
            source[s] = i
            heapq.heappush(heap, (0.0, s))
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for e in range(indptr[u], indptr[u + 1]):
            v = indices[e]
            if region[v] != region[u]:
                continue
            nd = d + weight[e]
            if nd < dist[v]:
                dist[v] = nd
                source[v] = source[u]
                heapq.heappush(heap, (nd, v))
    return dist, source


@njit(cache=True)
def _components(indptr, indices, region):  # pragma: no cover - compiled
    """Connected components along edges inside one region, (n,) int64 labels 0..r-1 in
    the order of their lowest node."""
    n = indptr.size - 1
    label = np.full(n, -1, np.int64)
    stack = np.empty(n, np.int64)
    count = 0
    for root in range(n):
        if label[root] >= 0:
            continue
        label[root] = count
        top = 0
        stack[0] = root
        while top >= 0:
            u = stack[top]
            top -= 1
            for e in range(indptr[u], indptr[u + 1]):
                v = indices[e]
                if label[v] < 0 and region[v] == region[u]:
                    label[v] = count
                    top += 1
                    stack[top] = v
        count += 1
    return label
