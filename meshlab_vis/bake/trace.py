"""Rays from every texel sample to the high-res surface, on all cores.

Under the cage rule every sample casts one ray from the cage inwards (back faces cost
one more each), in one pass. Under the nearest-surface rule three passes run: every
sample guesses the side of the nearest surface, and a right guess costs one ray
(``nearest.nearest_one_ray_first``). Every ``GUESS_ROWS``-th texel row of the first
sample offset guesses outward (pass 1); the other rows of that offset guess the side
found in the row below (pass 2); the other offsets guess the side their texel's first
sample found (pass 3: a sample is at most a texel away from it).
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from meshlab_vis.bake.raster import UVSamples
from meshlab_vis.bake.samples import SampleBaker
from meshlab_vis.geometry.rays import n_threads
from meshlab_vis.progress import Progress

#: Texel rows of the first sample offset traced first (one in GUESS_ROWS); the rest
#: guess their side from them.
GUESS_ROWS = 4
#: Samples traced and shaded per work item (cache-sized; items run on all cores).
SAMPLE_CHUNK = 1 << 18


@dataclass(frozen=True)
class Traced:
    """The result of :func:`trace_samples`: per-sample ``channels`` (k, width) float32,
    ``hit`` (k,) bool (False: no surface within the cage) and ``turned`` (k,) bool (the
    surface hit turns more than 90 degrees from the LOD), ``items`` work items (the
    chunk ids used), ``stats`` (seconds, CPU seconds and rays)."""

    channels: np.ndarray
    hit: np.ndarray
    turned: np.ndarray
    items: int
    stats: dict


def trace_samples(baker: SampleBaker, uvs: UVSamples, cage: float, progress: Progress) -> Traced:
    """Bake every sample of ``uvs`` within ``cage`` (model units) by ``baker``'s rule
    (for the nearest surface, the sides guessed as the module text says); chunks are
    numbered 0 .. items - 1 in pass order (they seed the AO and light rays). Reports
    progress from 0.35 to 0.8.
    """
    t0, cpu0 = time.perf_counter(), time.process_time()
    scene, res = baker.scene, uvs.res
    n_samples = uvs.face.size
    rays_before = scene.rays_cast
    height = baker.options.layout.column("height")
    channels = np.empty((n_samples, baker.options.layout.width), np.float32)
    hit = np.empty(n_samples, bool)
    turned = np.zeros(n_samples, bool)
    first = int(uvs.offset_start[1])
    seed = (uvs.texel[:first] // res) % GUESS_ROWS == 0
    if baker.rule == "cage":  # no sides to guess: one pass
        phases = [[slice(a, b) for a, b in _spans_of(n_samples)]]
    else:
        phases = [_pieces(np.flatnonzero(seed)), _pieces(np.flatnonzero(~seed)),
                  [slice(first + a, first + b) for a, b in _spans_of(n_samples - first)]]
    n_items = sum(len(items) for items in phases)
    guess = np.ones(res * res, np.float32)
    done, clock = [0], []

    def work(item):
        index, (phase, at) = item
        side = guess[uvs.texel[at]] if phase else None
        args = uvs.face[at], uvs.bary[at], cage, index
        if isinstance(at, slice):  # written in place
            baker.bake(*args, side=side, clock=clock, out=channels[at], hit_out=hit[at], turned_out=turned[at])
        else:
            bent = np.empty(at.size, bool)
            channels[at], hit[at] = baker.bake(*args, side=side, clock=clock, turned_out=bent)
            turned[at] = bent
        done[0] += 1
        progress.update(0.35 + 0.45 * done[0] / n_items, "tracing")

    items = list(enumerate((phase, at) for phase, pieces in enumerate(phases) for at in pieces))
    with ThreadPoolExecutor(n_threads()) as pool:
        for phase in range(len(phases)):
            list(pool.map(work, [item for item in items if item[1][0] == phase]))
            if phase == 0 and len(phases) > 1:
                seeds = np.flatnonzero(seed)
                guess[uvs.texel[seeds]] = np.where(channels[seeds, height] < 0, -1.0, 1.0)
                rows = np.arange(res) // GUESS_ROWS * GUESS_ROWS
                guess = guess.reshape(res, res)[rows].ravel()
            elif phase == 1:
                guess = np.ones(res * res, np.float32)
                guess[uvs.texel[:first]] = np.where(channels[:first, height] < 0, -1.0, 1.0)
    stats = {"trace_s": time.perf_counter() - t0,
             "trace_cpu_s": time.process_time() - cpu0,  # all threads: robust to other load
             "trace_rays": int(scene.rays_cast - rays_before)}
    # CPU seconds of all worker threads: interpolation and frames, ray casting (the
    # nearest-surface search), shading (hit normals, tangent space, AO and light rays).
    stats["frames_cpu_s"], stats["rays_cpu_s"], stats["shade_cpu_s"] = (float(x) for x in np.sum(clock, axis=0))
    return Traced(channels=channels, hit=hit, turned=turned, items=n_items, stats=stats)


def _spans_of(k: int) -> list[tuple[int, int]]:
    """[0, k) in work items of at most SAMPLE_CHUNK, as many as a multiple of the
    thread count and of equal size (no thread waits long at the end of a pass)."""
    threads = n_threads()
    items = -(-k // (SAMPLE_CHUNK * threads)) * threads
    bounds = np.linspace(0, k, items + 1).astype(np.int64)
    return [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


def _pieces(index: np.ndarray) -> list[np.ndarray]:
    """Sample indices in work items (``_spans_of``)."""
    return [index[a:b] for a, b in _spans_of(index.size)]
