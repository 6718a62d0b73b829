"""The compiled chart loops (subgraph, Lloyd, centers, smoothing, components, patch) against
a straightforward numpy / scipy.sparse.csgraph formulation of the same definitions, on
meshes with irregular (jittered) edge weights so that no two paths tie."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse import csgraph

from data_gen import displaced_sphere, flat_plane
from meshlab_vis.defaults import ATLAS
from meshlab_vis.geometry import charts


def _jittered_meshes():
    rng = np.random.default_rng(7)
    sphere, _ = displaced_sphere(subdivisions=3, amplitude=0.0)  # closed, 1280 faces
    V = sphere.V * (1.0 + 0.05 * rng.random((sphere.V.shape[0], 1)))
    plane = flat_plane(10)  # a disk, 200 faces
    W = plane.V + np.column_stack([0.02 * rng.standard_normal((plane.V.shape[0], 2)),
                                   0.1 * rng.standard_normal(plane.V.shape[0])])
    return [(V, sphere.F), (W, plane.F)]


def _ref_adjacency(graph, faces):
    local = np.full(graph.n_faces, -1)
    local[faces] = np.arange(faces.size)
    lp = local[graph.pairs]
    keep = (lp >= 0).all(axis=1)
    lp, w, n = lp[keep], graph.weight[keep], faces.size
    return sp.csr_matrix((np.r_[w, w], (np.r_[lp[:, 0], lp[:, 1]], np.r_[lp[:, 1], lp[:, 0]])), (n, n))


def _ref_within(A, label):
    """Only the edges between nodes of one label."""
    A = A.tocoo()
    keep = label[A.row] == label[A.col]
    return sp.csr_matrix((A.data[keep], (A.row[keep], A.col[keep])), A.shape)


def _ref_components(A, label):
    """Components inside labels, numbered in the order of their lowest node."""
    comp = csgraph.connected_components(_ref_within(A, label), directed=False)[1]
    rank = np.empty(comp.max() + 1, dtype=np.int64)
    rank[np.argsort(np.unique(comp, return_index=True)[1])] = np.arange(rank.size)
    return rank[comp]


def _ref_grow(A, seeds):
    src = csgraph.dijkstra(A, indices=seeds, min_only=True, return_predecessors=True)[2]
    which = np.full(A.shape[0], -1)
    which[seeds] = np.arange(seeds.size)
    return np.where(src >= 0, which[np.maximum(src, 0)], -1)


def _ref_centers(A, label, k):
    degree = np.diff(A.indptr)
    rows = np.repeat(np.arange(degree.size), degree)
    inside = np.bincount(rows[label[rows] == label[A.indices]], minlength=degree.size)
    border = np.flatnonzero((inside < degree) | (degree < degree.max()))
    depth = csgraph.dijkstra(_ref_within(A, label), indices=border if border.size else [0], min_only=True)
    depth[~np.isfinite(depth)] = 0.0
    best = np.full(k, -1)
    for r in range(k):  # of the deepest nodes the last
        nodes = np.flatnonzero(label == r)
        if nodes.size:
            best[r] = nodes[np.flatnonzero(depth[nodes] == depth[nodes].max())[-1]]
    return best


def _ref_lloyd(A, seeds, iterations):
    label = _ref_grow(A, seeds)
    for _ in range(iterations):
        moved = _ref_centers(A, label, seeds.size)
        moved = np.where(moved >= 0, moved, seeds)
        if np.array_equal(moved, seeds):
            break
        seeds = moved
        label = _ref_grow(A, seeds)
    return label


def _ref_smooth(neighbour, label, rounds):
    label = label.copy()
    for _ in range(rounds):
        L = np.where(neighbour >= 0, label[np.maximum(neighbour, 0)], -1)
        own = (L == label[:, None]).sum(axis=1)
        a, b, c = L.T
        pair = np.where((a == b) | (a == c), a, np.where(b == c, b, -1))
        move = (label >= 0) & (own <= 1) & (pair >= 0) & (pair != label)
        if not move.any():
            break
        label[move] = pair[move]
    return label


def _ref_farthest(A, k, first):
    seeds = list(first)
    dist = csgraph.dijkstra(A, indices=seeds, min_only=True)
    while len(seeds) < k:
        far = int(np.argmax(np.where(np.isfinite(dist), dist, -1.0)))
        if not dist[far] > 0:
            break
        seeds.append(far)
        dist = np.minimum(dist, csgraph.dijkstra(A, indices=far))
    return np.array(seeds)


def _ref_segment(graph, usable, n_charts, iterations, smoothing, neighbour):
    faces = np.flatnonzero(usable)
    A = _ref_adjacency(graph, faces)
    comp = _ref_components(A, np.zeros(faces.size, dtype=np.int64))
    first = np.unique(comp, return_index=True)[1]
    chart = np.full(graph.n_faces, -1)
    chart[faces] = _ref_lloyd(A, _ref_farthest(A, max(n_charts, first.size), first), iterations)
    chart = _ref_smooth(neighbour, chart, smoothing)
    chart[faces] = _ref_components(A, chart[faces])
    return chart


def _ref_bisect(graph, faces, iterations, smoothing, neighbour):
    A = _ref_adjacency(graph, faces)
    one = np.zeros(faces.size, dtype=np.int64)
    d0 = csgraph.dijkstra(A, indices=0)
    if not np.isfinite(d0).all():
        label = _ref_components(A, one)
    else:
        a = int(np.argmax(d0))
        b = int(np.argmax(csgraph.dijkstra(A, indices=a)))
        label = _ref_lloyd(A, np.array([a, b if b != a else (a + 1) % faces.size]), iterations)
        if smoothing:
            local = np.full(graph.n_faces + 1, -1)
            local[faces] = np.arange(faces.size)
            smoothed = _ref_smooth(local[neighbour[faces]], label, smoothing)
            label = smoothed if np.unique(smoothed).size > 1 else label
        label = _ref_components(A, label)
    return [faces[label == r] for r in np.unique(label)]


def _ref_patch(F, graph, faces):
    """(UV-vertex labels (mc, 3), mesh vertex per UV vertex, is_disk)."""
    mc = faces.size
    local = np.full(graph.n_faces, -1)
    local[faces] = np.arange(mc)
    glued = graph.corners[(local[graph.pairs] >= 0).all(axis=1)].reshape(-1, 2)
    glued = 3 * local[glued // 3] + glued % 3
    G = sp.csr_matrix((np.ones(len(glued)), (glued[:, 0], glued[:, 1])), (3 * mc, 3 * mc))
    label = _ref_components(G, np.zeros(3 * mc, dtype=np.int64))
    k = label.max() + 1
    vertex = np.empty(k, dtype=np.int64)
    vertex[label] = F[faces].ravel()
    Fl = label.reshape(mc, 3)
    e = np.sort(np.concatenate([Fl[:, [0, 1]], Fl[:, [1, 2]], Fl[:, [2, 0]]]), axis=1)
    n_edges = np.unique(e, axis=0).shape[0]
    parts = csgraph.connected_components(_ref_adjacency(graph, faces), directed=False)[0]
    return Fl, vertex, parts == 1 and k - n_edges + mc == 1


def _chart_cases(V, F):
    """The graph, its neighbours and test charts: all faces, the charts of a segmentation,
    two charts that do not touch (a disconnected face set, last), and many small charts
    (``small``: a few faces each, where Lloyd steps and smoothing meet their edge cases)."""
    usable = np.ones(F.shape[0], bool)
    graph = charts.face_graph(V, F, usable, crease_weight=ATLAS.crease_weight)
    nb = charts.neighbours(graph)
    label = charts.segment(graph, usable, 6, iterations=3, smoothing=2, neighbour=nb)
    tiny = charts.segment(graph, usable, F.shape[0] // 5, iterations=1)
    small = [np.flatnonzero(tiny == c) for c in range(min(tiny.max() + 1, 40))]
    sets = [np.arange(F.shape[0])] + [np.flatnonzero(label == c) for c in range(label.max() + 1)]
    touching = label[graph.pairs]
    for c in range(1, label.max() + 1):
        if not ((touching == 0).any(axis=1) & (touching == c).any(axis=1)).any():
            sets.append(np.flatnonzero((label == 0) | (label == c)))
            break
    assert len(sets) >= 6 and len(small) == 40
    return graph, nb, sets, small


@pytest.mark.parametrize("mesh", [0, 1], ids=["sphere", "plane"])
def test_bisect_matches_reference_and_parts_partition_the_chart(mesh):
    V, F = _jittered_meshes()[mesh]
    graph, nb, sets, small = _chart_cases(V, F)
    disconnected = 0
    for faces in sets + [f for f in small if f.size > 1]:
        for iterations, smoothing in [(2, 0), (2, ATLAS.smoothing), (0, 3)]:
            parts = charts.bisect(graph, faces, iterations=iterations, smoothing=smoothing, neighbour=nb)
            ref = _ref_bisect(graph, faces, iterations, smoothing, nb)
            assert len(parts) == len(ref) >= 2
            assert all(np.array_equal(p, r) for p, r in zip(parts, ref))
            np.testing.assert_array_equal(np.sort(np.concatenate(parts)), faces)
            for p in parts:
                assert csgraph.connected_components(_ref_adjacency(graph, p), directed=False)[0] == 1
        disconnected += csgraph.connected_components(_ref_adjacency(graph, faces), directed=False)[0] > 1
    assert disconnected == 1  # the disconnected case was exercised
    # Without neighbours there is no smoothing.
    no_nb = charts.bisect(graph, sets[0], smoothing=2)
    assert all(np.array_equal(p, r) for p, r in zip(no_nb, _ref_bisect(graph, sets[0], 2, 0, nb)))
    assert charts.bisect(graph, sets[0][:1]) == [sets[0][:1]]


@pytest.mark.parametrize("mesh", [0, 1], ids=["sphere", "plane"])
def test_chart_loops_match_reference(mesh):
    V, F = _jittered_meshes()[mesh]
    graph, nb, sets, small = _chart_cases(V, F)
    rng = np.random.default_rng(3)
    for faces in sets[1:]:
        A = _ref_adjacency(graph, faces)
        M = graph.matrix(faces)
        np.testing.assert_array_equal(M.toarray(), A.toarray())
        seeds = rng.choice(faces.size, 3, replace=False)
        np.testing.assert_array_equal(charts.grow(M, seeds), _ref_grow(A, seeds))
        np.testing.assert_array_equal(charts.lloyd(M, seeds, 4), _ref_lloyd(A, seeds, 4))
        label = rng.integers(0, 3, faces.size)
        np.testing.assert_array_equal(charts.centers(M, label, 4), _ref_centers(A, label, 4))
        np.testing.assert_array_equal(charts.split_components(M, label), _ref_components(A, label))
    usable = rng.random(F.shape[0]) > 0.05  # holes, maybe more than one component
    for n_charts, iterations, smoothing in [(5, 3, 2), (30, 1, 0)]:
        got = charts.segment(graph, usable, n_charts, iterations=iterations, smoothing=smoothing, neighbour=nb)
        np.testing.assert_array_equal(got, _ref_segment(graph, usable, n_charts, iterations, smoothing, nb))
        assert got.max() + 1 >= n_charts and (got[~usable] == -1).all() and (got[usable] >= 0).all()
    A, M = _ref_adjacency(graph, sets[0]), graph.matrix()
    np.testing.assert_array_equal(charts.farthest_seeds(M, 12, [4]), _ref_farthest(A, 12, [4]))
    label = np.where(rng.random(F.shape[0]) < 0.1, -1, rng.integers(0, 4, F.shape[0]))
    smoothed = charts.smooth(nb, label, 5)
    np.testing.assert_array_equal(smoothed, _ref_smooth(nb, label, 5))
    assert (smoothed != label).any() and (smoothed[label < 0] == -1).all()
    np.testing.assert_array_equal(graph.matrix().toarray(), _ref_adjacency(graph, sets[0]).toarray())


@pytest.mark.parametrize("mesh", [0, 1], ids=["sphere", "plane"])
def test_patch_matches_reference(mesh):
    V, F = _jittered_meshes()[mesh]
    graph, nb, sets, small = _chart_cases(V, F)
    halves = charts.bisect(graph, sets[0], neighbour=nb)
    for faces in sets + halves + small:
        piece = charts.patch(V, F, graph, faces)
        Fl, vertex, is_disk = _ref_patch(F, graph, faces)
        np.testing.assert_array_equal(piece.faces, faces)
        np.testing.assert_array_equal(piece.F, Fl)
        np.testing.assert_array_equal(piece.vertex, vertex)
        np.testing.assert_array_equal(piece.V, V[vertex])
        assert piece.is_disk == is_disk
    whole = charts.patch(V, F, graph, sets[0])
    # The closed sphere is no disk and needs no seam; the plane is one disk.
    assert whole.is_disk == (mesh == 1) and whole.vertex.size == V.shape[0]
    assert not charts.patch(V, F, graph, sets[-1]).is_disk  # two charts that do not touch
    if mesh == 1:  # a ring and a disk inside it: Euler characteristic 0 + 1, yet no disk
        r = np.abs(V[F].mean(axis=1)[:, :2]).max(axis=1)
        ring, disk = (r > 0.5) & (r < 0.8), r < 0.2
        assert charts.patch(V, F, graph, np.flatnonzero(ring)).is_disk is False
        assert charts.patch(V, F, graph, np.flatnonzero(disk)).is_disk is True
        assert charts.patch(V, F, graph, np.flatnonzero(ring | disk)).is_disk is False
    if mesh == 0 and len(halves) == 2:  # two connected halves of a sphere are disks
        assert all(charts.patch(V, F, graph, h).is_disk for h in halves)


def test_bisect_keeps_a_part_that_smoothing_would_swallow():
    # Face 0 reaches faces 1 and 2 only over long edges: the cut leaves it alone, all
    # three faces are border faces (each region's center is its last face), and
    # smoothing would move face 0 into the other part, leaving one part.
    graph = charts.FaceGraph(np.array([[0, 1], [0, 2], [1, 2]]), np.zeros((3, 2, 2), dtype=np.int64),
                             np.array([10.0, 10.0, 1.0]), 3)
    nb = charts.neighbours(graph)
    faces = np.arange(3)
    assert charts.smooth(nb, np.array([1, 0, 0]), 1).tolist() == [0, 0, 0]
    for smoothing in (0, 1):
        parts = charts.bisect(graph, faces, smoothing=smoothing, neighbour=nb)
        assert [p.tolist() for p in parts] == [[0], [1, 2]]
        assert [p.tolist() for p in _ref_bisect(graph, faces, 2, smoothing, nb)] == [[0], [1, 2]]


def test_grow_breaks_distance_ties_by_the_lower_node():
    # A path 0-1-2-...-6 of unit edges: with seeds 6 and 0, node 3 is 3 from both; of its
    # neighbours at distance 2, node 2 is settled first (the lower), relaxes it first and
    # keeps it. With seeds 4 and 0 the same holds for node 2 between nodes 1 and 3.
    path = sp.diags([np.ones(6), np.ones(6)], [-1, 1], format="csr")
    assert charts.grow(path, np.array([6, 0])).tolist() == [1, 1, 1, 1, 0, 0, 0]
    assert charts.grow(path, np.array([4, 0])).tolist() == [1, 1, 1, 0, 0, 0, 0]
