"""Simplification: the face target, a closed manifold result that stays on the surface."""

import numpy as np
import pytest

from data_gen import displaced_sphere, flat_plane
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.mesh import edge_topology


@pytest.mark.parametrize("staged", [False, True])
def test_simplify_hits_target_and_stays_close(staged):
    sphere, _ = displaced_sphere(subdivisions=5, amplitude=0.0)  # 20,480 faces
    result = simplify(sphere, faces=500, staged=staged)
    low = result.mesh
    assert abs(low.n_faces - 500) <= 4
    topo = edge_topology(low.F)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0
    # Every LOD vertex stays near the unit sphere.
    assert np.abs(np.linalg.norm(low.V, axis=1) - 1.0).max() < 0.02
    assert np.allclose(np.linalg.norm(low.N, axis=1), 1.0)


def test_simplify_rejects_bad_targets():
    plane = flat_plane(4)
    with pytest.raises(OptionError, match="only 32 faces"):
        simplify(plane, faces=40)
    with pytest.raises(OptionError, match="at least 4"):
        simplify(plane, faces=2)


def test_staged_prepass_on_both_halves_stays_close():
    from meshlab_vis.geometry.simplify import prepass

    sphere, _ = displaced_sphere(subdivisions=6, amplitude=0.0)  # 81,920 faces
    V, F = prepass(sphere.V, sphere.F, 8_000)
    assert 7_000 <= F.shape[0] <= 8_000
    topo = edge_topology(F)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0
    assert np.abs(np.linalg.norm(V, axis=1) - 1.0).max() < 1e-6  # original vertices kept


def test_fitting_moves_vertices_closer():
    from meshlab_vis.geometry.lod_fit import SurfaceReference, fit_vertices
    from meshlab_vis.geometry.simplify import fast_quadric

    sphere, _ = displaced_sphere(subdivisions=5, amplitude=0.0)
    V, F = fast_quadric(sphere.V, sphere.F, 200)
    reference = SurfaceReference(sphere.V, sphere.V, sphere.F)
    before = reference.estimate(V, F)
    fitted, after = fit_vertices(V, F, reference)
    assert after.mean < 0.8 * before.mean and after.max <= before.max * 1.05
    # Against the analytic surface: the fitted vertices stay near the unit sphere (they
    # move outward, so the flat faces straddle it instead of cutting inside).
    r = np.linalg.norm(fitted, axis=1)
    assert np.abs(r - 1.0).max() < 0.05 and np.median(r) > 1.0


_THREAD_SCRIPT = """
import threading, sys
import numpy as np
from data_gen import displaced_sphere
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.geometry.simplify import init_pymeshlab_on_main_thread, quadric_collapse
if sys.argv[1] == "init":
    init_pymeshlab_on_main_thread()
mesh = displaced_sphere(subdivisions=3, amplitude=0.02, frequency=5.0)[0]
def work():  # what a batch worker's task thread does: simplify, then trace
    quadric_collapse(mesh.V, mesh.F, 200)
    scene = RayScene(mesh.V, mesh.F)
    scene.wait()
    scene.intersect(np.zeros((100, 3)), np.random.default_rng(0).normal(size=(100, 3)))
thread = threading.Thread(target=work)
thread.start()
thread.join()
print("done")
"""


def test_pymeshlab_set_up_on_the_main_thread_lets_a_worker_thread_use_it_and_end():
    """pymeshlab used first on a thread that ends before the process (a batch worker's
    task thread): with its state set up on the main thread first, the process exits
    cleanly (set up on the ending thread, glibc aborted the process at exit)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    done = subprocess.run([sys.executable, "-c", _THREAD_SCRIPT, "init"], cwd=root, capture_output=True, text=True,
                          timeout=300, env={**os.environ, "PYTHONPATH": str(root)})
    assert done.returncode == 0 and done.stdout.strip() == "done", done.stderr[-2000:]
    assert "malloc" not in done.stderr and "Warning" not in done.stderr
