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
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from numba import njit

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

    @cached_property
    def csr(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(indptr, indices, weight, edge)`` of the symmetric adjacency over all faces:
        entry ``k`` of row ``f`` is the neighbour ``indices[k]`` across graph edge
        ``edge[k]`` (a row of :attr:`pairs`) of weight ``weight[k]``; built once."""
        e = self.pairs.shape[0]
        indptr, indices, order = _pairs_csr(self.n_faces, self.pairs[:, 0], self.pairs[:, 1])
        edge = order % e if e else order
        return indptr, indices, self.weight[edge].astype(np.float64), edge

    def subgraph(self, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(indptr, indices, weight)`` of the adjacency restricted to ``faces`` (sorted
        global ids, local numbering), rows in the order of :meth:`matrix`."""
        indptr, indices, weight, _ = self.csr
        return _subgraph(indptr, indices, weight, np.asarray(faces, dtype=np.int64))

    def matrix(self, faces: np.ndarray | None = None) -> sp.csr_matrix:
        """Symmetric weighted adjacency, (m, m) or restricted to ``faces`` (sorted local
        numbering), as a sparse matrix for ``scipy.sparse.csgraph``."""
        indptr, indices, weight = self.csr[:3] if faces is None else self.subgraph(faces)
        n = indptr.size - 1
        return sp.csr_matrix((weight, indices, indptr), shape=(n, n))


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
    indptr, indices, _, edge = graph.csr
    faces = np.asarray(faces, dtype=np.int64)
    label, vertex, is_disk = _patch(indptr, indices, edge, graph.corners, F, faces)
    return Patch(faces, V[vertex], label.reshape(faces.size, 3), vertex, bool(is_disk))


def grow(adjacency: sp.csr_matrix, seeds: np.ndarray) -> np.ndarray:
    """Assign every node to its nearest seed along the graph, (n,) int64 seed index
    (-1 where no seed is reachable)."""
    return _dijkstra(*_csr(adjacency), np.asarray(seeds, dtype=np.int64), _NO_REGION(adjacency))[1]


def centers(adjacency: sp.csr_matrix, label: np.ndarray, k: int) -> np.ndarray:
    """Per region the node farthest from the region's border, (k,) int64 (-1 for a region
    without nodes; of equally deep nodes the last).

    Border nodes have a neighbour in another region or fewer than the typical number of
    neighbours (they lie on a mesh boundary or a cut).
    """
    return _centers(*_csr(adjacency), np.asarray(label, dtype=np.int64), k)


def lloyd(adjacency: sp.csr_matrix, seeds: np.ndarray, iterations: int) -> np.ndarray:
    """Geodesic Lloyd relaxation: grow regions, move seeds to their centers, repeat.
    Returns the region label of every node, (n,) int64."""
    return _lloyd(*_csr(adjacency), np.asarray(seeds, dtype=np.int64), iterations)


def farthest_seeds(adjacency: sp.csr_matrix, k: int, first: np.ndarray) -> np.ndarray:
    """``first`` seeds plus farthest-point samples up to ``k`` seeds, (k',) int64."""
    return _farthest_seeds(*_csr(adjacency), k, np.asarray(first, dtype=np.int64))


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
    return _smooth(np.asarray(neighbour, dtype=np.int64), np.asarray(label, dtype=np.int64), rounds)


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
    faces = np.flatnonzero(usable)
    A = graph.subgraph(faces)
    comp = _components(*A[:2], np.zeros(faces.size, dtype=np.int64))
    first = np.unique(comp, return_index=True)[1]
    seeds = _farthest_seeds(*A, max(n_charts, first.size), first)
    chart = np.full(graph.n_faces, -1, dtype=np.int64)
    chart[faces] = _lloyd(*A, seeds, iterations)
    if smoothing:
        chart = smooth(neighbours(graph) if neighbour is None else neighbour, chart, smoothing)
    chart[faces] = _components(*A[:2], chart[faces])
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
    indptr, indices, weight, _ = graph.csr
    if neighbour is None:
        smoothing, neighbour = 0, np.empty((0, 3), dtype=np.int64)
    label, count = _bisect(indptr, indices, weight, np.asarray(faces, dtype=np.int64),
                           np.asarray(neighbour, dtype=np.int64), iterations, smoothing)
    return [faces[label == r] for r in range(count)]


# --------------------------------------------------------------------------- compiled loops
# Shortest paths, components, Lloyd steps and cuts on the small graphs of charts: scipy's
# csgraph validates and converts its input on every call, and building a sparse matrix per
# chart costs more than the search itself here. Charts are sorted global face ids; a
# chart's subgraph is read off the whole graph's rows (``FaceGraph.csr``), so the work per
# chart does not grow with the mesh.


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
    inf and -1 where none is reachable), along edges between nodes of one region.

    Nodes leave the heap in the order of ``(distance, node)``: ties go to the lower node."""
    n = indptr.size - 1
    dist = np.full(n, np.inf)
    source = np.full(n, -1, np.int64)
    # Every node is settled once and relaxes each of its edges once: at most one entry
    # per seed and per edge.
    key = np.empty(seeds.size + indices.size)
    node = np.empty(seeds.size + indices.size, np.int64)
    size = 0
    for i in range(seeds.size):
        s = seeds[i]
        if dist[s] > 0.0:
            dist[s] = 0.0
            source[s] = i
            size = _push(key, node, size, 0.0, s)
    while size > 0:
        d, u = key[0], node[0]
        size = _pop(key, node, size)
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
                size = _push(key, node, size, nd, v)
    return dist, source


@njit(cache=True)
def _push(key, node, size, k, v):  # pragma: no cover - compiled
    """Add ``(k, v)`` to the binary heap in the first ``size`` entries of ``key`` and
    ``node`` (ordered by key, then node); returns the new size."""
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if key[parent] < k or (key[parent] == k and node[parent] < v):
            break
        key[i], node[i] = key[parent], node[parent]
        i = parent
    key[i], node[i] = k, v
    return size + 1


@njit(cache=True)
def _pop(key, node, size):  # pragma: no cover - compiled
    """Drop the first entry of the binary heap of :func:`_push`; returns the new size."""
    size -= 1
    k, v = key[size], node[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and (key[child + 1] < key[child]
                                 or (key[child + 1] == key[child] and node[child + 1] < node[child])):
            child += 1
        if k < key[child] or (k == key[child] and v < node[child]):
            break
        key[i], node[i] = key[child], node[child]
        i = child
    key[i], node[i] = k, v
    return size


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


@njit(cache=True)
def _local(faces, g):  # pragma: no cover - compiled
    """Position of face ``g`` in the sorted ``faces``, -1 if it is not there."""
    i = np.searchsorted(faces, g)
    if i < faces.size and faces[i] == g:
        return i
    return -1


@njit(cache=True)
def _subgraph(indptr, indices, weight, faces):  # pragma: no cover - compiled
    """Rows of ``faces`` (sorted) keeping the entries to other faces of ``faces``, in
    local numbering: ``(indptr, indices, weight)``."""
    n = faces.size
    size = 0
    for i in range(n):
        size += indptr[faces[i] + 1] - indptr[faces[i]]
    sub_indptr = np.zeros(n + 1, np.int64)
    sub_indices = np.empty(size, np.int64)
    sub_weight = np.empty(size)
    k = 0
    for i in range(n):
        for e in range(indptr[faces[i]], indptr[faces[i] + 1]):
            j = _local(faces, indices[e])
            if j >= 0:
                sub_indices[k] = j
                sub_weight[k] = weight[e]
                k += 1
        sub_indptr[i + 1] = k
    return sub_indptr, sub_indices[:k], sub_weight[:k]


@njit(cache=True)
def _find(parent, x):  # pragma: no cover - compiled
    """Root of ``x`` in a union-find forest (with path halving)."""
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x


@njit(cache=True)
def _union(parent, x, y):  # pragma: no cover - compiled
    x, y = _find(parent, x), _find(parent, y)
    if x != y:
        parent[max(x, y)] = min(x, y)


@njit(cache=True)
def _roots(parent):  # pragma: no cover - compiled
    """Union-find sets as labels 0..r-1 in the order of their lowest member, and r."""
    label = np.full(parent.size, -1, np.int64)
    count = 0
    for x in range(parent.size):
        r = _find(parent, x)
        if label[r] < 0:
            label[r] = count
            count += 1
        label[x] = label[r]
    return label, count


@njit(cache=True)
def _patch(indptr, indices, edge, corners, F, faces):  # pragma: no cover - compiled
    """UV vertex per chart corner ((3 mc,) labels in the order of their lowest corner),
    the mesh vertex of each UV vertex, and whether the chart is a disk (see :class:`Patch`)."""
    mc = faces.size
    corner = np.arange(3 * mc)
    face = np.arange(mc)
    for i in range(mc):
        f = faces[i]
        for e in range(indptr[f], indptr[f + 1]):
            j = _local(faces, indices[e])
            if j <= i:  # outside the chart, or this edge was seen from face j
                continue
            _union(face, i, j)
            p = edge[e]
            for end in range(2):
                a, b = corners[p, end, 0], corners[p, end, 1]
                la = i if a // 3 == f else j
                lb = i if b // 3 == f else j
                _union(corner, 3 * la + a % 3, 3 * lb + b % 3)
    label, k = _roots(corner)
    vertex = np.empty(k, np.int64)
    keys = np.empty(3 * mc, np.int64)
    for i in range(mc):
        for s in range(3):
            vertex[label[3 * i + s]] = F[faces[i], s]
            a, b = label[3 * i + s], label[3 * i + (s + 1) % 3]
            keys[3 * i + s] = min(a, b) * k + max(a, b)
    keys.sort()
    n_edges = 0
    for x in range(keys.size):
        if x == 0 or keys[x] != keys[x - 1]:
            n_edges += 1
    n_face_parts = _roots(face)[1]
    return label, vertex, n_face_parts == 1 and k - n_edges + mc == 1


@njit(cache=True)
def _centers(indptr, indices, weight, label, k):  # pragma: no cover - compiled
    """:func:`centers` on ``(indptr, indices, weight)``."""
    n = indptr.size - 1
    best = np.full(k, -1, np.int64)
    if n == 0:
        return best
    full = 0
    for u in range(n):
        full = max(full, indptr[u + 1] - indptr[u])
    border = np.empty(n, np.int64)
    n_border = 0
    for u in range(n):
        inside = 0
        for e in range(indptr[u], indptr[u + 1]):
            if label[indices[e]] == label[u]:
                inside += 1
        degree = indptr[u + 1] - indptr[u]
        if inside < degree or degree < full:
            border[n_border] = u
            n_border += 1
    if n_border == 0:
        border[0] = 0
        n_border = 1
    depth = _dijkstra(indptr, indices, weight, border[:n_border], label)[0]
    for u in range(n):
        if not np.isfinite(depth[u]):
            depth[u] = 0.0
        r = label[u]
        if r >= 0 and (best[r] < 0 or depth[u] >= depth[best[r]]):
            best[r] = u
    return best


@njit(cache=True)
def _lloyd(indptr, indices, weight, seeds, iterations):  # pragma: no cover - compiled
    """:func:`lloyd` on ``(indptr, indices, weight)``."""
    seeds = seeds.copy()
    one = np.zeros(indptr.size - 1, np.int64)
    label = _dijkstra(indptr, indices, weight, seeds, one)[1]
    for _ in range(iterations):
        moved = _centers(indptr, indices, weight, label, seeds.size)
        same = True
        for i in range(seeds.size):
            if moved[i] < 0:
                moved[i] = seeds[i]
            same = same and moved[i] == seeds[i]
        if same:
            break
        seeds = moved
        label = _dijkstra(indptr, indices, weight, seeds, one)[1]
    return label


@njit(cache=True)
def _farthest_seeds(indptr, indices, weight, k, first):  # pragma: no cover - compiled
    """:func:`farthest_seeds` on ``(indptr, indices, weight)``."""
    n = indptr.size - 1
    one = np.zeros(n, np.int64)
    seeds = np.empty(max(k, first.size), np.int64)
    seeds[:first.size] = first
    count = first.size
    dist = _dijkstra(indptr, indices, weight, first, one)[0]
    while count < k:
        far, most = 0, -1.0
        for u in range(n):  # the first farthest reachable node
            if np.isfinite(dist[u]) and dist[u] > most:
                far, most = u, dist[u]
        if not most > 0:
            break
        seeds[count] = far
        count += 1
        near = _dijkstra(indptr, indices, weight, seeds[count - 1:count], one)[0]
        dist = np.minimum(dist, near)
    return seeds[:count].copy()


@njit(cache=True)
def _smooth(neighbour, label, rounds):  # pragma: no cover - compiled
    """:func:`smooth`: every round reads the labels of the round before."""
    label = label.copy()
    join = np.empty(label.size, np.int64)
    for _ in range(rounds):
        moved = False
        for u in range(label.size):
            a = label[neighbour[u, 0]] if neighbour[u, 0] >= 0 else -1
            b = label[neighbour[u, 1]] if neighbour[u, 1] >= 0 else -1
            c = label[neighbour[u, 2]] if neighbour[u, 2] >= 0 else -1
            own = (a == label[u]) + (b == label[u]) + (c == label[u])
            pair = a if (a == b or a == c) else (b if b == c else -1)
            join[u] = -1
            if label[u] >= 0 and own <= 1 and pair >= 0 and pair != label[u]:
                join[u] = pair
                moved = True
        if not moved:
            break
        for u in range(label.size):
            if join[u] >= 0:
                label[u] = join[u]
    return label


@njit(cache=True)
def _bisect(indptr, indices, weight, faces, neighbour, iterations, smoothing):  # pragma: no cover - compiled
    """:func:`bisect` of the sorted ``faces`` on the whole graph's ``(indptr, indices,
    weight)``: the part of every face (labels 0..r-1) and r. ``neighbour`` is used when
    ``smoothing > 0``."""
    indptr, indices, weight = _subgraph(indptr, indices, weight, faces)
    n = faces.size
    one = np.zeros(n, np.int64)
    seeds = np.zeros(1, np.int64)
    d0 = _dijkstra(indptr, indices, weight, seeds, one)[0]
    if not np.isfinite(d0).all():  # already disconnected: its components are the parts
        label = _components(indptr, indices, one)
    else:
        a = np.argmax(d0)
        seeds[0] = a
        b = np.argmax(_dijkstra(indptr, indices, weight, seeds, one)[0])
        if a == b:
            b = (a + 1) % n
        pair = np.empty(2, np.int64)
        pair[0], pair[1] = a, b
        label = _lloyd(indptr, indices, weight, pair, iterations)
        if smoothing > 0:
            local = np.full((n, 3), -1, np.int64)
            for i in range(n):
                for s in range(3):
                    if neighbour[faces[i], s] >= 0:
                        local[i, s] = _local(faces, neighbour[faces[i], s])
            smoothed = _smooth(local, label, smoothing)
            if (smoothed != smoothed[0]).any():  # smoothing may swallow a small part
                label = smoothed
        label = _components(indptr, indices, label)
    return label, label.max() + 1


def chart_contacts(V: np.ndarray, F: np.ndarray, graph: FaceGraph, label: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which charts touch and how much: pairs of charts ``(a, b)``, ``a < b``, that share
    graph edges, (p, 2) int64, and the total 3D length of the edges they share, (p,)
    float (model units). ``label`` (m,) is the chart of every face, -1 for none."""
    f, g = graph.pairs[:, 0], graph.pairs[:, 1]
    a, b = label[f], label[g]
    across = (a >= 0) & (b >= 0) & (a != b)
    ends = F.ravel()[graph.corners[across, :, 0]]  # the edge's two ends, as f has them
    length = np.linalg.norm(V[ends[:, 0]] - V[ends[:, 1]], axis=1)
    lo, hi = np.minimum(a[across], b[across]), np.maximum(a[across], b[across])
    key, inverse = np.unique(lo * (int(label.max()) + 1) + hi, return_inverse=True)
    n = int(label.max()) + 1
    return np.stack([key // n, key % n], axis=1), np.bincount(inverse, weights=length, minlength=key.size)
