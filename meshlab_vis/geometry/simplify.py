"""Simplification to a target face count: several single-pass candidates, the closest kept.

No one simplifier wins on every mesh. pymeshlab's quadric edge collapse (QEC) with topology
preserved is the closest on smooth scans, fast-simplification on many CAD parts and
scattered shells, and both let thin parts go: moving a vertex along a thin cylinder's
axis costs its side planes nothing, so a leg or a tail shrinks to a stub (a quadruped at
500 faces: 15% of the bounding-box diagonal). So :func:`simplify`

1. brings inputs above ``SIMPLIFY.staged_above`` faces down to an intermediate mesh of
   ``max(SIMPLIFY.staged_target, SIMPLIFY.intermediate_per_face * faces)`` faces first
   (:func:`prepass`: meshoptimizer's clustering to ``SIMPLIFY.sloppy_target`` faces, then
   its quadric simplifier on both cores, each half of the mesh with its cut locked);
2. runs the candidates on that mesh (or on the input): QEC with topology and normals
   preserved, and fast-simplification;
3. checks the best one for a collapsed part: dense vertices whose distance to the LOD is
   far above the mean get that distance as a per-vertex weight, and QEC runs again with
   the weights amplifying their quadrics, so the legs stay (a third candidate);
4. moves the vertices of the closest candidates towards the surface
   (:func:`~meshlab_vis.geometry.lod_fit.fit_vertices`) and keeps the one whose sampled
   Hausdorff distance, max and mean together, is smallest.

Candidates with more faces than the target (fast-simplification may overshoot) are
skipped. ``benchmarks/bench_corpus.py`` compares the result with each single pass on the
corpus, ``benchmarks/bench_pipeline.py`` with meshoptimizer, MeshLib and QEC on the
default model.

pymeshlab keeps a filter's last-used parameter values as the defaults of its next call in
the same process, so every QEC call here passes every parameter.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from meshlab_vis.defaults import DISTANCE, SIMPLIFY
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.lod_fit import Estimate, SurfaceReference, fit_vertices
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.mesh import Mesh, as_mesh
from meshlab_vis.progress import Progress, silent

#: QEC's parameters, all of them (see the module note on pymeshlab's sticky defaults):
#: pymeshlab's defaults with topology and normals preserved.
QEC_PARAMETERS = dict(
    targetperc=0.0, qualitythr=0.3, preserveboundary=False, boundaryweight=1.0, preservenormal=True,
    preservetopology=True, optimalplacement=True, planarquadric=False, planarweight=0.001,
    qualityweight=False, autoclean=True, selected=False,
)


@dataclass(frozen=True, eq=False)
class SimplifyResult:
    """The LOD (with area-weighted vertex normals) and how it was made.

    Attributes
    ----------
    mesh : Mesh
    staged : bool
        Whether a pre-pass made an intermediate mesh first.
    intermediate_faces : int
        The faces the candidates started from (the input's when not staged).
    method : str
        The candidate kept (``qec``, ``fast``, ``qec-weighted``; ``+fit`` when its vertices
        were fitted).
    candidates : dict
        Candidate name -> its sampled Hausdorff ``{"max", "mean", "faces"}`` (model units).
    """

    mesh: Mesh
    staged: bool
    intermediate_faces: int
    method: str = "qec"
    candidates: dict = field(default_factory=dict)


_MAIN_THREAD_MESHSET: list = []


def init_pymeshlab_on_main_thread() -> None:
    """Create pymeshlab's process-wide state (its first ``MeshSet``: its Qt plugins) on
    the calling thread, which must be one that lives until the process exits (the main
    thread). Call it before pymeshlab runs on any other thread.

    pymeshlab's plugins are Qt objects that belong to the thread that loaded them. Loaded
    on a thread that ends before the process (a batch worker's task thread, the viewer's
    job thread), their destructors at exit write into that thread's freed Qt data, and
    glibc aborts the process ("malloc_consolidate(): unaligned fastbin chunk detected").
    """
    if not _MAIN_THREAD_MESHSET:
        import numba
        import pymeshlab

        _MAIN_THREAD_MESHSET.append(pymeshlab.MeshSet())
        # pymeshlab's plugins bring an older libtbb: numba's first parallel loop would try
        # its TBB layer on it and warn before taking OpenMP, its choice without pymeshlab.
        numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]


def quadric_collapse(V: np.ndarray, F: np.ndarray, faces: int, *, weights: np.ndarray | None = None,
                     **parameters) -> tuple[np.ndarray, np.ndarray]:
    """pymeshlab's quadric edge collapse to ``faces`` faces.

    Parameters
    ----------
    V : (n, 3) float, F : (m, 3) int
    weights : (n,) float or None
        Per-vertex error amplification (QEC's quality weighting): a vertex weighted 100
        resists collapse as if its error were 100 times larger.
    parameters
        Overrides of :data:`QEC_PARAMETERS`.

    Returns V2 : (n2, 3) float64, F2 : (m2, 3) int64.
    """
    import pymeshlab

    params = dict(QEC_PARAMETERS)
    params.update(parameters)
    ms = pymeshlab.MeshSet()
    F32 = np.ascontiguousarray(F, np.int32)
    if weights is None:
        ms.add_mesh(pymeshlab.Mesh(np.ascontiguousarray(V, np.float64), F32))
    else:
        ms.add_mesh(pymeshlab.Mesh(np.ascontiguousarray(V, np.float64), F32,
                                   v_scalar_array=np.ascontiguousarray(weights, np.float64)))
        params["qualityweight"] = True
    ms.meshing_remove_unreferenced_vertices()
    ms.meshing_remove_duplicate_faces()
    ms.meshing_repair_non_manifold_edges()
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(faces), **params)
    ms.meshing_remove_unreferenced_vertices()
    m = ms.current_mesh()
    return np.array(m.vertex_matrix(), np.float64), np.array(m.face_matrix(), np.int64)


def fast_quadric(V: np.ndarray, F: np.ndarray, faces: int) -> tuple[np.ndarray, np.ndarray]:
    """fast-simplification's quadric collapse (single-threaded, no quality checks) to
    about ``faces`` faces. Returns V2 : (n2, 3) float64, F2 : (m2, 3) int64."""
    import fast_simplification

    reduction = 1.0 - min(1.0, faces / max(F.shape[0], 1))
    V2, F2 = fast_simplification.simplify(
        np.ascontiguousarray(V, np.float32), np.ascontiguousarray(F, np.int32), target_reduction=reduction
    )
    return np.asarray(V2, np.float64), np.asarray(F2, np.int64)


def _compact(V: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The vertices a flat index buffer uses, and the faces renumbered onto them."""
    used, F = np.unique(idx, return_inverse=True)
    return np.ascontiguousarray(V[used], np.float64), F.reshape(-1, 3).astype(np.int64)


def _meshopt(V32: np.ndarray, idx: np.ndarray, faces: int, options: int = 0) -> np.ndarray:
    """meshoptimizer's quadric simplifier on an index buffer (original vertices kept)."""
    import meshoptimizer

    out = np.empty_like(idx)
    n = meshoptimizer.simplify(out, idx, V32, target_index_count=3 * int(faces), target_error=1.0,
                               options=options)
    return out[:n]


def prepass(V: np.ndarray, F: np.ndarray, target_faces: int) -> tuple[np.ndarray, np.ndarray]:
    """Fast pre-decimation of a large mesh to about ``target_faces`` faces.

    meshoptimizer first clusters vertices on a grid down to ``SIMPLIFY.sloppy_target``
    faces (a cell about 1/600 of the model: far below any part an LOD of a few thousand
    faces keeps), then its quadric simplifier halves the rest on both cores: the mesh is
    cut in two at the median of its longest axis and each half simplified with its cut
    locked (meshoptimizer releases the GIL), then the joined mesh once more to the
    target, seam included. meshoptimizer keeps original vertex positions, so halves
    join without welding; QEC places the final vertices.

    Returns V2 : (n2, 3) float64, F2 : (m2, 3) int64.
    """
    import meshoptimizer

    V32 = np.ascontiguousarray(V, np.float32)
    idx = np.ascontiguousarray(F, np.uint32).ravel()
    if F.shape[0] > SIMPLIFY.sloppy_target:
        out = np.empty_like(idx)
        n = meshoptimizer.simplify_sloppy(out, idx, V32, target_index_count=3 * SIMPLIFY.sloppy_target,
                                          target_error=1.0)
        idx = out[:n]
    Vc, Fc = _compact(V, idx)
    V32 = Vc.astype(np.float32)
    centre = Vc[Fc].mean(axis=1)
    axis = int(np.argmax(np.ptp(Vc, axis=0)))
    left = centre[:, axis] < np.median(centre[:, axis])
    halves = [np.ascontiguousarray(Fc[part], np.uint32).ravel() for part in (left, ~left)]
    results: list = [None, None]

    def run(i: int) -> None:
        results[i] = _meshopt(V32, halves[i], target_faces // 2, meshoptimizer.SIMPLIFY_LOCK_BORDER)

    workers = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    joined = np.concatenate(results)
    idx = _meshopt(V32, joined, target_faces)
    return _compact(Vc, idx)


def check_faces(faces: int, input_faces: int) -> None:
    """Raise :class:`OptionError` unless ``faces`` is a possible target for an input of
    ``input_faces`` triangles (at least 4, fewer than the input's)."""
    if faces < 4:
        raise OptionError(f"--faces {faces}: need at least 4 faces for a closed LOD")
    if faces >= input_faces:
        raise OptionError(
            f"--faces {faces}: the input has only {input_faces:,} faces; ask for fewer faces"
        )


def collapse_weights(V: np.ndarray, low_V: np.ndarray, low_F: np.ndarray) -> np.ndarray | None:
    """Per-vertex QEC weights (n,) that protect the parts an LOD lost, or None if none.

    A vertex of ``V`` whose distance to the LOD exceeds ``SIMPLIFY.collapse_ratio`` times
    the mean is on a collapsed part (a leg, a finger, a tail): it is weighted
    ``1 + (d / mean)^2`` (capped at ``SIMPLIFY.max_weight``), which makes QEC keep it.
    """
    import igl

    d2, _, _ = igl.point_mesh_squared_distance(V, low_V, low_F)
    d = np.sqrt(np.maximum(d2, 0.0))
    mean = float(d.mean())
    if mean <= 0.0 or d.max() < SIMPLIFY.collapse_ratio * mean:
        return None
    return np.minimum(1.0 + (d / mean) ** 2, SIMPLIFY.max_weight)


def _score(est: Estimate, best_max: float, best_mean: float) -> float:
    """Max and mean, each relative to the best candidate's, added (lower is better)."""
    return est.max / max(best_max, 1e-300) + est.mean / max(best_mean, 1e-300)


def _choose(estimates: dict[str, Estimate], single_pass: dict[str, Estimate]) -> str:
    """The candidate to keep: the smallest max and mean together (:func:`_score`) among
    those at least as close as every single pass (mean no larger than the best single
    pass's, max within ``SIMPLIFY.max_tolerance`` of the best), or overall if none is."""
    best_max = min(e.max for e in estimates.values())
    best_mean = min(e.mean for e in estimates.values())
    pass_max = min(e.max for e in single_pass.values())
    pass_mean = min(e.mean for e in single_pass.values())
    admissible = [name for name, e in estimates.items()
                  if e.mean <= pass_mean and e.max <= SIMPLIFY.max_tolerance * pass_max]
    return min(admissible or estimates, key=lambda name: _score(estimates[name], best_max, best_mean))


def simplify(mesh: Mesh, *, faces: int, staged: bool | None = None, progress: Progress | None = None) -> SimplifyResult:
    """Simplify ``mesh`` to about ``faces`` triangles (at most ``faces``, give or take
    QEC's last collapse; fewer where preserving the topology stops it earlier).

    Parameters
    ----------
    faces : int
        Target face count (at least 4).
    staged : bool or None
        Force or forbid the pre-pass; ``None`` decides by size.

    Raises
    ------
    OptionError
        ``faces`` below 4 or not below the input's face count.
    """
    progress = progress or silent()
    check_faces(faces, mesh.n_faces)
    intermediate = max(SIMPLIFY.staged_target, SIMPLIFY.intermediate_per_face * faces)
    if staged is None:
        staged = mesh.n_faces > SIMPLIFY.staged_above and intermediate < mesh.n_faces // 2
    V, F = mesh.V, mesh.F
    if staged:
        progress.update(0.05, "pre-pass (meshoptimizer, both cores)")
        V, F = prepass(mesh.V, mesh.F, min(intermediate, mesh.n_faces // 2))
    rng = np.random.default_rng(0)
    take = rng.choice(mesh.n_vertices, size=min(SIMPLIFY.reference_points, mesh.n_vertices), replace=False)
    # Pool the two sides' means as distance.hausdorff does (its sample counts' ratio).
    pooling = min(DISTANCE.samples, mesh.n_vertices) / DISTANCE.low_samples
    # Small inputs get as many LOD samples as the Hausdorff stage takes (the max of a
    # sampled side grows with its samples); the staged path fewer, for speed.
    low_samples = SIMPLIFY.reference_low_samples if staged else DISTANCE.low_samples
    reference = SurfaceReference(mesh.V[np.sort(take)], V, F, low_samples=low_samples, pooling=pooling)
    limit = faces + max(4, faces // 50)

    candidates: dict[str, tuple[np.ndarray, np.ndarray, Estimate]] = {}

    def add(name: str, V2: np.ndarray, F2: np.ndarray) -> None:
        if F2.shape[0] <= limit and F2.shape[0] >= 1:
            candidates[name] = (V2, F2, reference.estimate(V2, F2))

    progress.update(0.3, "quadric edge collapse")
    add("qec", *quadric_collapse(V, F, faces))
    progress.update(0.5, "fast quadric collapse")
    add("fast", *fast_quadric(V, F, faces))
    if "qec" in candidates:
        weights = collapse_weights(V, *candidates["qec"][:2])
        if weights is not None:
            progress.update(0.6, "quadric edge collapse, collapsed parts weighted")
            add("qec-weighted", *quadric_collapse(V, F, faces, weights=weights))
    if not candidates:  # only an overshooting fast pass: take QEC as it is
        V2, F2 = quadric_collapse(V, F, faces)
        candidates["qec"] = (V2, F2, reference.estimate(V2, F2))

    progress.update(0.8, "fitting vertices to the surface")
    single_pass = {name: c[2] for name, c in candidates.items() if name != "qec-weighted"}
    best_max = min(c[2].max for c in candidates.values())
    best_mean = min(c[2].mean for c in candidates.values())
    ranked = sorted(candidates, key=lambda name: _score(candidates[name][2], best_max, best_mean))
    for name in ranked[: SIMPLIFY.fitted_candidates]:
        V2, F2, est = candidates[name]
        fitted, est_fit = fit_vertices(V2, F2, reference, start=est, iterations=SIMPLIFY.fit_iterations)
        if fitted is not V2:
            candidates[name + "+fit"] = (fitted, F2, est_fit)
    estimates = {name: c[2] for name, c in candidates.items()}
    method = _choose(estimates, single_pass or estimates)
    V2, F2, _ = candidates[method]
    return SimplifyResult(
        mesh=as_mesh(V2, F2, N=vertex_normals(V2, F2)), staged=bool(staged), intermediate_faces=int(F.shape[0]),
        method=method,
        candidates={name: {"max": c[2].max, "mean": c[2].mean, "faces": int(c[1].shape[0])}
                    for name, c in candidates.items()},
    )
