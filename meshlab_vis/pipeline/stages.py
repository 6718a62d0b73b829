"""The chain, defined once: each stage's name, the results it reads, the options its
result depends on, and the library function it calls; one runner that runs them in
order, times each and reports progress.

=========  ===================  ============================================  =========================
stage      reads                options                                       calls
=========  ===================  ============================================  =========================
simplify   the input mesh       faces                                         geometry.simplify
hausdorff  simplify             (none)                                        geometry.distance
atlas      simplify             method, res, gutter                           geometry.atlas
tangents   atlas                (none)                                        geometry.tangents
bake       tangents, hausdorff  samples, cage, ao_rays, light, object_space,  bake.maps
                                bake_rule, basecolor
original   the input mesh       view_size, frame_repeats, shadows, msaa, up,  pipeline.comparison
                                basecolor                                     (in the background)
render     original, tangents,  view_size, frame_repeats, shadows, msaa, up   pipeline.comparison
           bake
compare    render               (none)                                        pipeline.comparison
=========  ===================  ============================================  =========================

``demo`` runs the whole chain; the viewer runs it up to ``bake`` through a
:class:`~meshlab_vis.pipeline.cache.StageCache` (a stage's cache key is its name, its
options and its inputs' keys, so moving one slider re-runs only what lies downstream);
``bake`` gives its LOW mesh as the results of ``simplify`` (and of ``atlas`` when LOW has
UVs) and runs the rest. ``original`` (the dense view, seconds of OpenGL that need only the
input) runs on its own thread from the start, beside the simplifiers, the Hausdorff
distance and the atlas, which use one core.
"""

from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable

from meshlab_vis.bake.maps import BakeResult, bake_maps, default_cage
from meshlab_vis.defaults import DEMO
from meshlab_vis.geometry.atlas import Atlas, build_atlas
from meshlab_vis.geometry.distance import Hausdorff, VertexTree, hausdorff, needs_vertex_tree
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.geometry.simplify import SimplifyResult, simplify
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.mesh import Mesh
from meshlab_vis.pipeline.comparison import compare, render_comparison, render_original
from meshlab_vis.pipeline.options import Options
from meshlab_vis.progress import Progress, silent


class Run:
    """One pass of the chain: the input, the options, the results so far.

    Attributes
    ----------
    high : Mesh
        The input mesh (with vertex normals when the chain bakes).
    options : Options
    progress : Progress
    results : dict
        Stage name -> result (given ones included).
    """

    def __init__(self, high: Mesh, options: Options, progress: Progress, results: dict):
        self.high = high
        self.options = options
        self.progress = progress
        self.results = results
        self._scene: RayScene | None = None
        self._tree: VertexTree | None = None
        #: Set by a background stage's runner: blocks until the chain waits for the stage.
        self.wait_quiet: Callable[[], None] | None = None

    def mesh(self, stage: str) -> Mesh:
        """The mesh a stage produced (a stage's result is a mesh or holds one as ``.mesh``)."""
        result = self.results[stage]
        return result if isinstance(result, Mesh) else result.mesh

    def start_vertex_tree(self) -> None:
        """Start the k-d tree over ``high``'s vertices that the Hausdorff stage measures
        with (dense inputs), on its own thread beside the simplifiers."""
        if self._tree is None and needs_vertex_tree(self.high):
            self._tree = VertexTree(self.high.V)

    def vertex_tree(self) -> VertexTree | None:
        return self._tree

    def start_ray_scene(self) -> None:
        """Start the BVH over ``high`` on Embree's threads: it builds while the earlier
        stages run (the simplifiers and the atlas use one core)."""
        if self._scene is None:
            self._scene = RayScene(self.high.V, self.high.F)

    def ray_scene(self) -> RayScene:
        self.start_ray_scene()
        return self._scene


@dataclass(frozen=True)
class Stage:
    """A step of the chain.

    Attributes
    ----------
    name : str
    inputs : tuple of str
        Stages whose results it reads.
    options : tuple of str
        ``Options`` fields its result depends on.
    compute : callable(Run) -> result
    describe : callable(Run) -> str, or None
        The progress line's text; None for a stage that reports its own sub-stages
        (``render`` times each view).
    label : str or None
        The stage's name in the progress and its timings (default ``name``).
    background : bool
        Run on its own thread, beside the stages before it in the table, from the
        moment its inputs are known (the original's view, which reads only the input
        mesh: its seconds of OpenGL overlap the single-threaded simplifiers).
    """

    name: str
    inputs: tuple[str, ...]
    options: tuple[str, ...]
    compute: Callable[[Run], Any]
    describe: Callable[[Run], str] | None = None
    label: str | None = None
    background: bool = False

    @property
    def shown_as(self) -> str:
        return self.label or self.name


def bake_cage(high: Mesh, options: Options, distance: Hausdorff | None) -> float:
    """The bake's ray distance (model units): ``options.cage``, or from the Hausdorff
    ``distance`` between ``high`` and the LOD when that is None."""
    return options.cage if options.cage is not None else default_cage(distance.max, high.bbox_diagonal())


def _bake(run: Run) -> BakeResult:
    o = run.options
    cage = bake_cage(run.high, o, run.results["hausdorff"])
    return bake_maps(run.high, run.results["tangents"], res=o.res, samples=o.samples, cage=cage,
                     ao_rays=o.ao_rays, light=o.light, object_space=o.object_space, basecolor=o.basecolor,
                     scene=run.ray_scene(), progress=run.progress, rule=o.bake_rule)


def _bake_message(run: Run) -> str:
    o = run.options
    maps = "normal + base colour maps" if o.basecolor else "normal map"
    return f"{maps} {o.res}x{o.res}, {o.samples} samples/texel"


#: The options every view depends on (the original's and the LOD's alike), and how they
#: reach ``pipeline.comparison``'s renderers.
VIEW_OPTIONS = ("view_size", "frame_repeats", "shadows", "multi_samples", "up")


def _view_arguments(o: Options) -> dict:
    """The :data:`VIEW_OPTIONS` of ``o`` as the renderers' keyword arguments."""
    return dict(size=o.view_size, repeats=o.frame_repeats, shadows=o.shadows, multi_samples=o.multi_samples, up=o.up)


STAGES: tuple[Stage, ...] = (
    Stage("simplify", (), ("faces",),
          lambda run: simplify(run.high, faces=run.options.faces, progress=run.progress),
          lambda run: f"{run.high.n_faces:,} -> {run.options.faces:,} faces"),
    Stage("hausdorff", ("simplify",), (),
          lambda run: hausdorff(run.high, run.mesh("simplify"), tree=run.vertex_tree()),
          lambda run: ""),
    Stage("atlas", ("simplify",), ("method", "res", "gutter"),
          lambda run: build_atlas(run.mesh("simplify"), method=run.options.method, resolution=run.options.res,
                                  gutter=run.options.gutter, progress=run.progress),
          lambda run: f"{run.options.res} px, gutter {run.options.gutter}"),
    Stage("tangents", ("atlas",), (),
          lambda run: compute_tangents(run.mesh("atlas")),
          lambda run: ""),
    Stage("bake", ("tangents", "hausdorff"),
          ("samples", "cage", "ao_rays", "light", "object_space", "bake_rule", "basecolor"),
          _bake, _bake_message),
    Stage("original", (), (*VIEW_OPTIONS, "basecolor"),
          lambda run: render_original(run.high, colour=run.options.basecolor and run.high.has_color,
                                      **_view_arguments(run.options), progress=run.progress,
                                      before_timing=run.wait_quiet),
          lambda run: f"{run.options.view_size}x{run.options.view_size}", label="render high", background=True),
    Stage("render", ("original", "tangents", "bake"), VIEW_OPTIONS,
          lambda run: render_comparison(run.high, run.results["tangents"], run.results["bake"],
                                        **_view_arguments(run.options), original=run.results["original"],
                                        scene=run.ray_scene() if run.results["bake"].basecolor is not None else None,
                                        progress=run.progress)),
    Stage("compare", ("render",), (),
          lambda run: compare(run.results["render"]),
          lambda run: ""),
)

BY_NAME = {stage.name: stage for stage in STAGES}
#: The stages that make the LOD and its maps (what the viewer runs).
LOD_STAGES = ("simplify", "hausdorff", "atlas", "tangents", "bake")


def stage_keys(mesh_key, options: Options) -> dict[str, tuple]:
    """The cache key of every stage: its name, its options' values and its inputs' keys
    (``mesh_key``, which identifies the input mesh, for the first)."""
    keys: dict[str, tuple] = {}
    for stage in STAGES:
        upstream = tuple(keys[name] for name in stage.inputs) or (mesh_key,)
        keys[stage.name] = (stage.name, tuple(getattr(options, name) for name in stage.options), upstream)
    return keys


def needed(until: str, given=()) -> list[str]:
    """The stages, in chain order, that produce ``until`` when ``given`` are known."""
    want, todo = set(), [until]
    while todo:
        name = todo.pop()
        if name in want or name in given:
            continue
        want.add(name)
        todo.extend(BY_NAME[name].inputs)
    return [stage.name for stage in STAGES if stage.name in want]


def run_stages(high: Mesh, options: Options, *, until: str = "compare", given: dict | None = None,
               cache=None, mesh_key=None, progress: Progress | None = None, overlap: bool = True) -> dict:
    """Run the chain on ``high`` up to the stage ``until``.

    Parameters
    ----------
    high : Mesh
    options : Options
        Validated here (against ``high``) unless every stage comes from ``cache``.
    given : dict or None
        Results known already (stage name -> result), e.g. ``{"simplify": low}`` to bake
        onto a mesh of one's own; those stages do not run.
    cache : StageCache or None
        Where results are looked up and kept, under ``stage_keys(mesh_key, options)``.
    progress : Progress or None
        Each stage runs in ``progress.stage(name)``: its wall time lands in
        ``progress.timings``.
    overlap : bool
        Run the background stages (the original's view) and the Hausdorff stage's k-d
        tree beside the others; False runs everything in turn on this thread (a batch
        worker held to one thread).

    Returns
    -------
    dict
        Stage name -> result, for every stage run, read from the cache or given.
    """
    progress = progress or silent()
    results = dict(given or {})
    order = needed(until, results)
    keys = stage_keys(mesh_key, options) if cache is not None else {}
    to_compute = order if cache is None else cache.plan_keys({name: keys[name] for name in order})
    if to_compute:  # (results in a cache were made with valid options)
        options.validate(high if "simplify" in to_compute else None)
    if "bake" in to_compute and high.N is None:
        high = high.replace(N=vertex_normals(high.V, high.F))
    run = Run(high, options, progress, results)
    if "bake" in to_compute:
        run.start_ray_scene()
    if "hausdorff" in to_compute and overlap:
        run.start_vertex_tree()
    if cache is not None:
        cache.begin()
    # Background stages start as soon as their inputs are known (not with a cache, which
    # looks each stage up in turn, nor without ``overlap``).
    beside = _Beside(run) if cache is None and overlap else None
    try:
        for name in order:
            if beside is not None:
                beside.start_ready(order, results)
            stage = BY_NAME[name]

            def compute(stage=stage):
                if stage.describe is None:
                    return stage.compute(run)
                with progress.stage(stage.shown_as, stage.describe(run)):
                    return stage.compute(run)

            if beside is not None and name in beside.running:
                results[name] = beside.join(name)
            else:
                results[name] = compute() if cache is None else cache.get(name, keys[name], compute)
    finally:
        if beside is not None:
            beside.stop()
    return results


def _lowered(compute, run: "Run"):
    """``compute(run)`` on a thread whose scheduling priority is lowered to
    ``DEMO.background_nice`` first. The threads a native library starts from it (Mesa's
    llvmpipe rasterizer threads, made with the view's GL context) inherit the value, so
    the stages of the chain, which the wall time waits for, come first on the cores and
    the view beside them uses what they leave free."""
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), DEMO.background_nice)
    except (AttributeError, OSError):  # not Linux, or not allowed: the view just shares the cores
        pass
    return compute(run)


class _Beside:
    """The background stages of one :func:`run_stages` call, each on its own thread with
    a detached progress (``Progress.detached``), joined where the chain reaches them.

    A stage's ``Run.wait_quiet`` blocks until then: what it measures (the original's
    timed frames) waits for the moment the chain waits for it, so the work it ran beside
    does not slow what it times.
    """

    def __init__(self, run: Run):
        self.run = run
        self.running: dict[str, dict] = {}

    def start_ready(self, order: list[str], results: dict) -> None:
        """Start every background stage of ``order`` whose inputs are all in ``results``."""
        from concurrent.futures import ThreadPoolExecutor

        for name in order:
            stage = BY_NAME[name]
            if not stage.background or name in self.running or name in results:
                continue
            if all(i in results for i in stage.inputs):
                job = {"progress": self.run.progress.detached(), "quiet": threading.Event(), "waited": 0.0}
                own = Run(self.run.high, self.run.options, job["progress"], self.run.results)
                own._scene = self.run._scene
                own.wait_quiet = lambda job=job: self._wait(job)
                job["pool"] = ThreadPoolExecutor(max_workers=1, thread_name_prefix=name)
                job["started"] = time.perf_counter()
                job["future"] = job["pool"].submit(_lowered, stage.compute, own)
                self.running[name] = job

    @staticmethod
    def _wait(job: dict) -> None:
        start = time.perf_counter()
        while not job["quiet"].wait(0.05):
            job["progress"].check()
        job["waited"] += time.perf_counter() - start

    def join(self, name: str):
        """The stage's result once it is done (its error raised here); its busy time
        (waiting excluded) and line go to the chain's progress."""
        job = self.running.pop(name)
        job["quiet"].set()
        try:
            result = job["future"].result()
        finally:
            job["pool"].shutdown(wait=True)
        stage = BY_NAME[name]
        busy = time.perf_counter() - job["started"] - job["waited"]
        self.run.progress.record(stage.shown_as, busy, stage.describe(self.run) if stage.describe else "")
        return result

    def stop(self) -> None:
        """Cancel and wait for stages still running (the chain failed or stopped before
        them): nothing is left drawing after the call returns."""
        for job in self.running.values():
            job["progress"].cancel()
            job["pool"].shutdown(wait=True)
        self.running.clear()


@dataclass(frozen=True, eq=False)
class LodResult:
    """The LOD with UVs and tangents, its atlas, the bake and the Hausdorff distance."""

    low: Mesh
    atlas: Atlas
    bake: BakeResult
    hausdorff: Hausdorff
    staged: bool
    intermediate_faces: int

    @classmethod
    def from_results(cls, results: dict) -> "LodResult":
        simplified: SimplifyResult = results["simplify"]
        return cls(low=results["tangents"], atlas=results["atlas"], bake=results["bake"],
                   hausdorff=results["hausdorff"], staged=simplified.staged,
                   intermediate_faces=simplified.intermediate_faces)


def build_lod(high: Mesh, options: Options | None = None, *, cache=None, mesh_key=None,
              progress: Progress | None = None) -> LodResult:
    """Simplify, parametrize, compute tangents and bake a normal map of ``high``."""
    results = run_stages(high, options or Options(), until="bake", cache=cache, mesh_key=mesh_key,
                         progress=progress)
    return LodResult.from_results(results)
