"""The built-in default model: a scaly Stanford bunny of about 3.6 million triangles.

Recipe (deterministic, seeded):

1. the Stanford bunny that pymeshlab ships as test data (56,172 faces, bbox diagonal 1);
2. three Loop subdivisions (smooth limit surface, 3,595,008 faces);
3. procedural scales: seed points spread over the surface (``SCALE_SIZE`` apart on
   average, from ``SEED``), and a dome per Worley cell,
   ``h(p) = SCALE_HEIGHT * (1 - (d1 / d2)^2)`` with d1, d2 the distances to the nearest
   and second-nearest seed; every vertex moves by ``h`` along its smooth normal.

The scales are about 1% of the model in size: far below what 500 triangles can carry,
well within what a 2048 normal map resolves. The result is cached as ``.npz`` in the
user cache directory (``MESHLAB_VIS_CACHE`` overrides it) and loads in about a second.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from meshlab_vis.errors import MeshError
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.io.npz import save_npz
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import Mesh, as_mesh, face_areas
from meshlab_vis.pipeline.disk_cache import cache_dir
from meshlab_vis.progress import Progress, silent

#: Bump when the recipe changes so stale caches are not reused.
RECIPE_VERSION = 1
SEED = 20261212
SUBDIVISIONS = 3
SCALE_SIZE = 0.014  # mean seed spacing, fraction of the bbox diagonal (which is 1)
SCALE_HEIGHT = 0.0022  # dome height, fraction of the bbox diagonal


def bunny_path() -> Path:
    """Path of the Stanford bunny OBJ inside the installed pymeshlab package."""
    import pymeshlab

    path = Path(pymeshlab.__file__).parent / "tests" / "sample_meshes" / "bunny.obj"
    if not path.exists():
        raise MeshError(
            f"the Stanford bunny is missing from the installed pymeshlab ({path}); "
            "reinstall pymeshlab or pass --input with your own mesh"
        )
    return path


def default_model_path() -> Path:
    return cache_dir() / f"default_bunny_scales_v{RECIPE_VERSION}.npz"


def scale_height_field(points: np.ndarray, normals: np.ndarray, area: float, *, seed: int = SEED,
                       size: float = SCALE_SIZE, height: float = SCALE_HEIGHT) -> np.ndarray:
    """Worley-dome height of the scales at surface points, (k,) float.

    Seeds are a seeded random subset of ``points`` (as many as ``area / size^2``);
    only seeds whose normal agrees with the point's (dot > 0) form cells across thin
    parts, which keeps the ears' two sides independent.
    """
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed)
    n_seeds = max(8, int(round(area / size**2)))
    seed_idx = rng.choice(points.shape[0], size=min(n_seeds, points.shape[0]), replace=False)
    tree = cKDTree(points[seed_idx])
    dist, idx = tree.query(points, k=4, workers=-1)
    # Cells across a thin part (the ears) would leak through; drop back-facing seeds.
    facing = np.einsum("kjc,kc->kj", normals[seed_idx][idx], normals) > 0.0
    dist = np.where(facing, dist, np.inf)
    dist.sort(axis=1)
    d1, d2 = dist[:, 0], dist[:, 1]
    valid = np.isfinite(d2) & (d2 > 0)
    ratio = np.ones_like(d1)
    ratio[valid] = d1[valid] / d2[valid]
    return height * (1.0 - ratio**2)


def build_default_model(progress: Progress | None = None, *, subdivisions: int = SUBDIVISIONS) -> Mesh:
    """Build the default model from scratch (about 10 s on 2 cores).

    ``subdivisions`` below the default gives the same recipe on fewer faces (tests).
    """
    import pymeshlab

    progress = progress or silent()
    base = load_mesh(bunny_path())
    progress.update(0.1, "Loop subdivision")
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(base.V, base.F.astype(np.int32)))
    ms.meshing_surface_subdivision_loop(iterations=subdivisions, threshold=pymeshlab.PercentageValue(0))
    m = ms.current_mesh()
    V = np.ascontiguousarray(m.vertex_matrix(), dtype=np.float64)
    F = np.ascontiguousarray(m.face_matrix(), dtype=np.int64)
    del ms
    progress.update(0.5, "procedural scales")
    N = vertex_normals(V, F)
    area = float(face_areas(V, F).sum())
    h = scale_height_field(V, N, area)
    V = V + h[:, None] * N
    progress.update(0.8, "normals")
    return as_mesh(V, F, N=vertex_normals(V, F))


def default_model(progress: Progress | None = None, *, rebuild: bool = False) -> tuple[Mesh, Path]:
    """Load the cached default model, building and caching it first if needed.

    Returns the mesh and the path of the cached file (what ``metrics.json`` names as
    ``input``). The cache is written atomically (temp file, then rename).
    """
    path = default_model_path()
    if path.exists() and not rebuild:
        try:
            return load_mesh(path), path
        except Exception:  # a corrupt cache is rebuilt rather than reported
            pass
    mesh = build_default_model(progress)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".npz", dir=path.parent)
    os.close(fd)
    try:
        save_npz(mesh, tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return mesh, path
