"""The simplifier on the corpus' hard cases: thin parts kept, never farther than the
single passes, the corpus itself."""

import numpy as np
import pytest

from data_gen import corpus, hard_cases
from meshlab_vis.errors import MeshError
from meshlab_vis.geometry.distance import hausdorff
from meshlab_vis.geometry.simplify import collapse_weights, fast_quadric, quadric_collapse, simplify
from meshlab_vis.mesh import as_mesh, edge_topology


@pytest.fixture(scope="module")
def quadruped():
    return hard_cases.quadruped(spacing=0.012)  # ~28k faces


def test_quadruped_keeps_its_legs(quadruped):
    # At 150 faces every single pass shortens the legs to stubs (15-17% of the diagonal);
    # the collapse check weights them and QEC keeps them.
    diag = quadruped.bbox_diagonal()
    free = hausdorff(quadruped, as_mesh(*quadric_collapse(quadruped.V, quadruped.F, 150, preservetopology=False)))
    qec = hausdorff(quadruped, as_mesh(*quadric_collapse(quadruped.V, quadruped.F, 150)))
    assert min(free.max, qec.max) > 0.08 * diag  # the case is hard: the peers lose the legs
    result = simplify(quadruped, faces=150)
    ours = hausdorff(quadruped, result.mesh)
    assert ours.max < 0.06 * diag and ours.max < 0.5 * min(free.max, qec.max)
    assert ours.mean <= qec.mean
    assert result.mesh.n_faces <= 150 + 4
    # Each foot (a leg's lowest dense vertex) lies on the LOD's legs.
    low_V = result.mesh.V
    for sx in (-0.3, 0.3):
        for sz in (-0.09, 0.09):
            near = np.linalg.norm(quadruped.V[:, [0, 2]] - [sx + 0.02, sz], axis=1) < 0.05
            foot = quadruped.V[near][np.argmin(quadruped.V[near, 1])]
            nearest = low_V[np.linalg.norm(low_V - foot, axis=1).argmin()]
            assert np.linalg.norm(nearest - foot) < 0.05 * diag


def test_collapse_check_finds_lost_legs_only(quadruped):
    V, F = quadric_collapse(quadruped.V, quadruped.F, 150, preservetopology=False)
    w = collapse_weights(quadruped.V, V, F)
    assert w is not None and w.max() > 10.0
    # The strongly weighted vertices are on the lost thin parts (hind legs and tail, all
    # below the body's axis at y = 0.55), the body's core keeps weights near 1.
    strong = w > 50.0
    assert strong.sum() > 50 and quadruped.V[strong, 1].max() < 0.5
    core = (np.abs(quadruped.V[:, 0]) < 0.2) & (np.abs(quadruped.V[:, 1] - 0.55) < 0.1)
    assert np.median(w[core]) < 3.0
    sphere = hard_cases.many_components(count=1)
    Vs, Fs = quadric_collapse(sphere.V, sphere.F, 200)
    assert collapse_weights(sphere.V, Vs, Fs) is None


@pytest.mark.parametrize("name", ["cow", "gear"])
def test_at_least_as_close_as_the_single_passes(name):
    high = corpus.load(name)
    result = simplify(high, faces=500)
    ours = hausdorff(high, result.mesh)
    single = [hausdorff(high, as_mesh(*run(high.V, high.F, 500))) for run in (quadric_collapse, fast_quadric)]
    assert ours.max <= 1.1 * min(h.max for h in single)
    assert ours.mean <= min(h.mean for h in single)
    topo = edge_topology(result.mesh.F)
    assert topo["nonmanifold_edges"] == 0
    assert set(result.candidates) >= {"qec", "fast"} and result.method in result.candidates


def test_qec_calls_do_not_leak_parameters():
    # pymeshlab keeps a filter's last values as the next call's defaults; every call
    # here passes them all, so an earlier call with other settings changes nothing.
    high = corpus.load("cow")
    first = quadric_collapse(high.V, high.F, 300)
    quadric_collapse(high.V, high.F, 300, planarquadric=True, qualitythr=0.9, preservetopology=False)
    again = quadric_collapse(high.V, high.F, 300)
    assert np.array_equal(first[1], again[1]) and np.allclose(first[0], again[0])


def test_corpus_has_the_hard_cases():
    assert len(corpus.CORPUS) >= 12
    for name in ("bunny", "bone", "airplane", "cow", "bunny10k_textured", "colored_airplane", "quadruped",
                 "hand", "gear", "many_components", "cow_z_up", "spot", "fandisk"):
        assert name in corpus.CORPUS
    for name in corpus.names(small=True):
        mesh = corpus.load(name)
        assert mesh.n_faces > 1000 and np.isfinite(mesh.V).all()
    up = corpus.load("cow_z_up")
    cow = corpus.load("cow")
    assert np.allclose(np.ptp(up.V, axis=0), np.ptp(cow.V, axis=0)[[0, 2, 1]])
    with pytest.raises(MeshError, match="no corpus mesh named 'nope'"):
        corpus.load("nope")


def test_hard_cases_are_closed_manifolds():
    for mesh, components in ((hard_cases.gear(teeth=6, segments=2, rings=2, layers=2), 1),
                             (hard_cases.many_components(count=5, subdivisions=1), 5),
                             (hard_cases.hand(spacing=0.02), 1)):
        topo = edge_topology(mesh.F)
        assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0
        # Outward winding: the signed volume is positive.
        a, b, c = (mesh.V[mesh.F[:, i]] for i in range(3))
        assert np.einsum("ij,ij->i", a, np.cross(b, c)).sum() > 0
        import scipy.sparse as sp
        from scipy.sparse.csgraph import connected_components

        n = mesh.n_vertices
        e = mesh.F[:, [0, 1, 1, 2]].reshape(-1, 2)
        count, _ = connected_components(sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)))
        assert count == components


def test_layered_cases_join_the_corpus_when_present():
    layered = ("eyeball_socket", "mouth_interior", "sheet_over_body", "nested_shells")
    if not corpus._has_layered():
        assert not set(layered) & set(corpus.CORPUS)
        pytest.skip("data_gen.layered is not in this tree")
    assert set(layered) <= set(corpus.CORPUS)
    mesh = corpus.load("nested_shells")
    assert mesh.n_faces > 1000
