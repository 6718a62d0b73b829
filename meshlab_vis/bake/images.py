"""Map images: gutter filling (dilation + pull-push), encoding and atomic PNG writes.

Maps are float arrays indexed ``[y, x]`` with y growing with v (see ``raster``); PNG
files have their first row at the top (v = 1), so writing flips rows and reading
flips them back.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from meshlab_vis.bake import kernels
from meshlab_vis.geometry.rays import n_threads

#: Rows below which image kernels run on the calling thread alone.
PARALLEL_ROWS = 64


def by_rows(kernel, h: int, *args, pool: ThreadPoolExecutor | None = None) -> list:
    """``kernel(*args, y0, y1)`` over bands of the rows [0, h), one band per core when
    a thread ``pool`` is given and h is large (the kernels release the GIL); returns
    each band's result."""
    if pool is None or h < PARALLEL_ROWS:
        return [kernel(*args, 0, h)]
    bands = np.linspace(0, h, n_threads() + 1).astype(np.int64)
    return list(pool.map(lambda ab: kernel(*args, ab[0], ab[1]), zip(bands[:-1], bands[1:])))


def image_pool() -> ThreadPoolExecutor:
    """A thread pool with one thread per core for ``by_rows``."""
    return ThreadPoolExecutor(n_threads())


def _dilate(out: np.ndarray, state: np.ndarray, texels: int, pool) -> None:
    """Dilate float32 ``out`` (h, w, c) in place by ``texels`` rings; ``state`` (h, w)
    uint8 1 where filled, updated."""
    h = out.shape[0]
    for _ in range(texels):
        if sum(by_rows(kernels.dilate_ring, h, out, state, pool=pool)) == 0:
            break
        by_rows(kernels.commit_ring, h, state, pool=pool)


def dilate(values: np.ndarray, filled: np.ndarray, texels: int) -> tuple[np.ndarray, np.ndarray]:
    """Grow filled regions by ``texels`` rings, each empty texel taking the mean of its
    filled 8-neighbours.

    values : (h, w, c) float, filled : (h, w) bool. Returns new (values, filled), the
    values as float32 (one compiled pass over the image per ring).
    """
    out = np.array(values, dtype=np.float32, order="C")
    state = filled.astype(np.uint8)
    with image_pool() as pool:
        _dilate(out, state, texels, pool)
    return out, state.astype(bool)


def _pull_push(values: np.ndarray, weight: np.ndarray, pool) -> np.ndarray:
    """:func:`pull_push` on float32 C-contiguous ``values``, which it overwrites."""
    levels = [(values, np.clip(weight, 0.0, 1.0).astype(np.float32))]
    while max(levels[-1][1].shape) > 1:
        vals, w = levels[-1]
        shape = ((w.shape[0] + 1) // 2, (w.shape[1] + 1) // 2)
        coarse, coarse_w = np.empty(shape + vals.shape[2:], np.float32), np.empty(shape, np.float32)
        by_rows(kernels.pull, shape[0], vals, w, coarse, coarse_w, pool=pool)
        levels.append((coarse, coarse_w))
    filled = levels[-1][0]
    for vals, w in reversed(levels[:-1]):
        by_rows(kernels.push, vals.shape[0], vals, w, filled, pool=pool)
        filled = vals
    return filled


def pull_push(values: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Fill texels of zero weight smoothly from their surroundings (Gortler et al. 1996).

    Pull: a pyramid of weight-averaged 2x2 reductions; push: from the coarsest level
    down, each texel blends its own value with the coarser level's by (1 - weight).
    values : (h, w, c) float, weight : (h, w) float in [0, 1]. Returns (h, w, c)
    float32. Texels of weight 1 are returned unchanged.
    """
    with image_pool() as pool:
        return _pull_push(np.array(values, dtype=np.float32, order="C"), weight, pool)


def fill_gutter(values: np.ndarray, filled: np.ndarray, dilate_texels: int = 2, *,
                pool: ThreadPoolExecutor | None = None, overwrite: bool = False) -> np.ndarray:
    """Dilation by ``dilate_texels`` rings, then pull-push for all remaining empty texels
    (float32, on all cores, or on ``pool``'s threads). With ``overwrite`` a float32
    C-contiguous ``values`` is filled in place (and returned); otherwise it is copied."""
    if pool is None:
        with image_pool() as own:
            return fill_gutter(values, filled, dilate_texels, pool=own, overwrite=overwrite)
    out = (np.asarray if overwrite else np.array)(values, dtype=np.float32, order="C")
    state = filled.astype(np.uint8)
    _dilate(out, state, dilate_texels, pool)
    if state.all() or not state.any():
        return out
    return _pull_push(out, state, pool)


def encode_normals(n: np.ndarray, *, green: str = "opengl") -> np.ndarray:
    """Unit vectors (..., 3) in [-1, 1] -> colours (..., 3) in [0, 1] (rgb = n / 2 + 1/2).

    ``green="directx"`` flips Y (DirectX / Unreal convention); OpenGL (+Y, glTF) is the
    default.
    """
    n = np.asarray(n, dtype=np.float64)
    if green == "directx":
        n = n * np.array([1.0, -1.0, 1.0])
    elif green != "opengl":
        raise ValueError(f"green must be 'opengl' or 'directx', got {green!r}")
    return np.clip(n * 0.5 + 0.5, 0.0, 1.0)


def decode_normals(rgb: np.ndarray) -> np.ndarray:
    """Colours (..., 3) in [0, 1] -> unit vectors (2 rgb - 1, normalized)."""
    n = 2.0 * np.asarray(rgb, np.float64) - 1.0
    return n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)


def height_to_unit(height: np.ndarray, *, symmetric: bool = False) -> np.ndarray:
    """A height map (model units) as values in [0, 1]: its range stretched to [0, 1]
    (the PNG encoding ``bake`` records in ``bake.json``), or, ``symmetric``, 0.5 on the
    LOD surface and the larger of the two extremes at 0 or 1 (for display). A flat map
    gives 0.5 everywhere."""
    if symmetric:
        span = float(np.max(np.abs(height))) or 1.0
        return 0.5 + 0.5 * height / span
    low, span = float(height.min()), float(height.max() - height.min())
    return (height - low) / span if span > 0 else np.full_like(height, 0.5)
