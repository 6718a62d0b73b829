"""The viewer's state and actions, without widgets.

A :class:`ViewerController` holds the loaded model and its cache key, the LOD, the stage
cache (in memory and on disk) and the running job; it loads files, runs the pipeline
(:meth:`~meshlab_vis.pipeline.cache.StageCache.run`), exports the LOD, writes the
comparison report (``pipeline.comparison`` / ``pipeline.demo`` / ``report.demo``, as
``meshlab-vis demo`` writes it) and records errors. Long work runs in a
:class:`~meshlab_vis.viewer.worker.Job`; the results come back on the thread that owns
the controller, announced by signals the window (or a script, or a test) reacts to.
Only Qt's core module is used: a controller works without a window.
"""

from __future__ import annotations

import os
import threading
from dataclasses import replace
from pathlib import Path
from typing import Protocol

import numpy as np
from PySide6.QtCore import QObject, Signal

from meshlab_vis.defaults import VIEWER
from meshlab_vis.errors import MeshError, MeshlabVisError, OutputError
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.geometry.simplify import init_pymeshlab_on_main_thread
from meshlab_vis.geometry.up_axis import UpAxis, check_up, detect_up
from meshlab_vis.io.gltf import write_glb
from meshlab_vis.io.obj import write_obj_bundle
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import Mesh, bounds as mesh_bounds
from meshlab_vis.pipeline.cache import StageCache
from meshlab_vis.pipeline.comparison import render_comparison
from meshlab_vis.pipeline.demo import comparison_result
from meshlab_vis.pipeline.options import Options
from meshlab_vis.progress import Progress
from meshlab_vis.render.live_shadows import ground_plane
from meshlab_vis.render.materials import PhongMaterial
from meshlab_vis.render.scene import framing, make_actor
from meshlab_vis.report.demo import write_demo
from meshlab_vis.viewer.worker import Job


def _file_key(path) -> tuple:
    """What identifies a file's contents for the caches: resolved path, mtime, size."""
    st = os.stat(path)
    return (str(Path(path).resolve()), st.st_mtime_ns, st.st_size)


class ModelSource(Protocol):
    """Where the viewer's models come from: mesh files, and a built-in model when there is
    one (``meshlab-vis view`` passes the command line's, ``commands.inputs.INPUTS``)."""

    def load(self, path: Path | None, progress: Progress) -> tuple[Mesh, Path]:
        """The mesh at ``path`` (None: the built-in model) and the file it came from."""

    def default_path(self) -> Path | None:
        """Where the built-in model is cached (it may not exist yet), or None."""


class FileSource:
    """Mesh files only: no built-in model."""

    def load(self, path: Path | None, progress: Progress) -> tuple[Mesh, Path]:
        if path is None:
            raise MeshError("this viewer has no built-in model: open a mesh file (File > Open)")
        return load_mesh(path), Path(path)

    def default_path(self) -> Path | None:
        return None


class ViewerController(QObject):
    """The model, its LOD and the jobs that make them.

    Parameters
    ----------
    disk_cache : DiskCache or None
        Where loaded meshes and stage results are kept between runs (None: memory only).
    parent : QObject or None

    Attributes
    ----------
    high : Mesh or None
        The loaded model (with vertex normals).
    high_path : Path or None
        Its file (the built-in model's file for the default model).
    high_key : tuple or None
        Its cache key: resolved path, modification time (ns), size (bytes).
    high_bounds : (2, 3) float array or None
        Its bounding-box corners, lowest first.
    high_actor : vtkActor or None
        A Phong actor of ``high``, built on the loading thread for the first view of it.
    up : UpAxis or None
        The model's up axis and why (``given_up`` if set, else detected from the file and
        the shape: :func:`~meshlab_vis.geometry.up_axis.detect_up`).
    given_up : str or None
        The up axis the user gave ("x", "y", "z"; None: detect it for each model).
    ground : Mesh or None
        The shadow-receiving square under the model (two triangles), facing ``up``.
    lod : LodResult or None
        The last pipeline result for the model (None after a load, until a run ends).
    cache : StageCache
        Every stage's recent results; ``cache.ran`` / ``cache.loaded`` tell what the
        last run computed and read from disk.
    job : Job or None
        The running job (one at a time).
    errors : list of str
        Every error reported so far, oldest first.

    Signals
    -------
    loaded()
        A model finished loading (the ``high*`` attributes and ``ground`` are set).
    lod_ready()
        A pipeline run finished (``lod`` is set).
    report_saved(directory)
        A comparison report was written into ``directory`` (a Path).
    planned(stages)
        A pipeline run is about to start and will compute ``stages`` (list of str; the
        others come from a cache).
    job_started(name), job_progressed(stage, fraction, message)
    job_ended()
        The running job answered (done, failed or cancelled): another may start.
    job_failed(message), job_cancelled()
    error_raised(message)
        An error was recorded (a failed job's included).
    status(message, milliseconds)
        A notice to show for that long (0: until the next one).
    """

    loaded = Signal()
    lod_ready = Signal()
    report_saved = Signal(object)
    planned = Signal(list)
    job_started = Signal(str)
    job_progressed = Signal(str, float, str)
    job_ended = Signal()
    job_failed = Signal(str)
    job_cancelled = Signal()
    error_raised = Signal(str)
    status = Signal(str, int)

    def __init__(self, disk_cache=None, parent: QObject | None = None, *, source: ModelSource | None = None,
                 up: str | None = None):
        super().__init__(parent)
        self.given_up = None if up is None else check_up(up)
        self.up: UpAxis | None = None
        self.source = source or FileSource()
        self.disk_cache = disk_cache
        self.cache = StageCache(disk=disk_cache)
        self.high = None
        self.high_path: Path | None = None
        self.high_key = None
        self.high_bounds = None
        self.high_actor = None
        self.ground = None
        self.lod = None
        self.job: Job | None = None
        self.errors: list[str] = []
        #: Started jobs whose thread may still run -> what to do with their result.
        self._jobs: dict[Job, object] = {}

    # ------------------------------------------------------------------ errors, jobs
    def error(self, message: str) -> None:
        """Record an error and announce it (``error_raised``)."""
        self.errors.append(message)
        self.error_raised.emit(message)

    def _busy(self) -> bool:
        if self.job is None:
            return False
        self.status.emit(f"busy: {self.job.name} is running (cancel it first)", VIEWER.notice_ms)
        return True

    def start_job(self, name: str, fn, on_success) -> bool:
        """Run ``fn(progress)`` in the background, then ``on_success(result)`` here.

        Returns False (and says so in ``status``) while another job runs.
        """
        if self._busy():
            return False
        job = Job(name, fn, self)
        self.job = job
        self._jobs[job] = on_success
        self.job_started.emit(name)
        # Connected to this object's own slots (never to lambdas): a job's queued results
        # then die with the controller instead of reaching a deleted one.
        job.progressed.connect(self.job_progressed)
        job.succeeded.connect(self._job_succeeded)
        job.failed.connect(self._job_failed)
        job.cancelled.connect(self._job_cancelled)
        job.finished.connect(self._job_finished)
        self.status.emit(f"{name}...", 0)
        job.start()
        return True

    def _release(self, job: Job) -> None:
        # The controller is free for the next job as soon as this one has answered, before
        # its thread has wound down (a handler may start the next job right away).
        if self.job is job:
            self.job = None
            self.job_ended.emit()

    def _job_succeeded(self, result) -> None:
        job = self.sender()
        self._release(job)
        self._jobs[job](result)

    def _job_failed(self, message: str) -> None:
        self._release(self.sender())
        self.error(message)
        self.job_failed.emit(message)

    def _job_cancelled(self) -> None:
        self._release(self.sender())
        self.status.emit("cancelled", VIEWER.notice_ms)
        self.job_cancelled.emit()

    def _job_finished(self) -> None:
        job = self.sender()
        self._release(job)
        del self._jobs[job]
        job.deleteLater()

    def cancel_job(self) -> None:
        """Ask the running job to stop (it stops at its next progress check)."""
        if self.job is not None:
            self.job.cancel()
            self.status.emit(f"cancelling {self.job.name}...", 0)

    def shutdown(self) -> None:
        """Cancel the running job and wait (``VIEWER.close_wait_ms`` at most each) for
        every job's thread to stop (one that has answered may still be winding down):
        call it before the controller goes away."""
        if self.job is not None:
            self.job.cancel()
        for job in list(self._jobs):
            job.wait(VIEWER.close_wait_ms)

    # ------------------------------------------------------------------ files
    def open_path(self, path: Path | None) -> bool:
        """Load ``path`` (None: the built-in default model) in the background.

        Emits ``loaded`` when done, ``job_failed`` when the file cannot be read. Returns
        False if it could not start (another job runs).
        """
        default = self.source.default_path() if path is None else None
        if default is not None and not default.exists():
            init_pymeshlab_on_main_thread()  # building the built-in model uses pymeshlab

        disk = self.disk_cache
        given_up = self.given_up

        def load(progress):
            with progress.stage("load", str(path) if path else "default model"):
                real = path if path is not None else default
                key = _file_key(real) if real is not None and os.path.exists(real) else None
                mesh = disk.get_mesh(key) if disk is not None and key is not None else None
                fresh = mesh is None
                if fresh:
                    mesh, real = self.source.load(path, progress)
                    if mesh.N is None:
                        mesh = mesh.replace(N=vertex_normals(mesh.V, mesh.F))
                    key = _file_key(real)
                # Built here, off the window's thread: the actor (its VTK copy of the
                # arrays), the bounds (all the views' framing needs) and the ground.
                actor = make_actor(mesh, PhongMaterial())
                bounds = np.array(mesh_bounds(mesh.V))
                up = detect_up(real, mesh.V, mesh.F, given=given_up)
                ground = ground_plane(bounds, up=up.axis)
            if fresh and disk is not None:
                # Written meanwhile: the window shows the model without waiting for it.
                threading.Thread(target=disk.put_mesh, args=(key, mesh), name="mesh cache").start()
            return mesh, Path(real), key, actor, bounds, up, ground

        return self.start_job("load", load, self._loaded)

    def _loaded(self, result) -> None:
        (self.high, self.high_path, self.high_key, self.high_actor, self.high_bounds, self.up,
         self.ground) = result
        self.lod = None
        self.loaded.emit()

    def set_up(self, axis: str | None) -> None:
        """Stand the model on ``axis`` ("x", "y", "z"; None: detect it, as for the next
        models too); the ground moves under it. The views follow on their next framing
        (:meth:`lighting`)."""
        self.given_up = None if axis is None else check_up(axis)
        if self.high is not None:
            self.up = detect_up(self.high_path, self.high.V, self.high.F, given=self.given_up)
            self.ground = ground_plane(self.high_bounds, up=self.up.axis)

    def export(self, path: Path) -> list[Path]:
        """Write the LOD and its normal map: ``.obj`` (+ ``.mtl`` + PNG) or ``.glb``.

        Returns the files written ([] after an error, which is recorded).
        """
        try:
            if self.lod is None:
                raise OutputError("nothing to export yet: run the pipeline first")
            if self.high_path is not None and path.resolve() == self.high_path.resolve():
                raise OutputError(f"{path}: that is the input file; choose another name")
            rgb = self.lod.bake.normal_texels
            if path.suffix.lower() == ".glb":
                written = [write_glb(path, self.lod.low, rgb, basecolor_rgb=self.lod.bake.basecolor_texels)]
            else:
                written = write_obj_bundle(path, self.lod.low, rgb)
        except MeshlabVisError as exc:
            self.error(str(exc))
            return []
        self.status.emit("exported " + ", ".join(p.name for p in written), VIEWER.result_ms)
        return written

    def save_report(self, out_dir: Path, options: Options) -> bool:
        """Write the current comparison as ``meshlab-vis demo`` would, into ``out_dir``.

        The three views are rendered off-screen as the batch report renders them (one
        camera and light, the report's size) on this thread, which owns the OpenGL
        contexts; the comparison and the files are made in the background. ``options``:
        the pipeline options the LOD was made with (their face count, resolution, samples
        and gutter go into the report). Emits ``report_saved(out_dir)`` when done. Returns
        False if it could not start.
        """
        if self.lod is None:
            self.error("no comparison yet: run the pipeline first")
            return False
        if self._busy():
            return False
        options = Options(faces=options.faces, res=options.res, samples=options.samples, gutter=options.gutter,
                          up=self.up.axis)
        high, lod, input_path = self.high, self.lod, self.high_path
        rendering = Progress(stream=None)
        self.status.emit("rendering the report's views...", 0)
        try:
            views = render_comparison(high, lod.low, lod.bake, size=options.view_size, repeats=options.frame_repeats,
                                      shadows=options.shadows, up=options.up, progress=rendering)
        except MeshlabVisError as exc:
            self.error(str(exc))
            return False

        def work(progress):
            progress.timings.update(rendering.timings)
            result = comparison_result(options, input_path, high, lod, views, progress)
            with progress.stage("write", str(out_dir)):
                return write_demo(result, out_dir)

        def done(directory):
            self.status.emit(f"report saved in {directory}", VIEWER.result_ms)
            self.report_saved.emit(Path(directory))

        return self.start_job("report", work, done)

    # ------------------------------------------------------------------ pipeline
    def _model_options(self, options: Options) -> Options:
        """``options`` for the loaded model: a model with colour also bakes its base colour."""
        return replace(options, basecolor=self.high is not None and self.high.has_color)

    def plan(self, options: Options) -> list[str]:
        """The stages a run with ``options`` would compute for the loaded model (every
        stage when none is loaded)."""
        return self.cache.plan(self.high_key, self._model_options(options))

    def run_pipeline(self, options: Options) -> bool:
        """Make the loaded model's LOD for ``options`` in the background, computing only
        the stages no cache holds. Emits ``planned(stages)`` and then ``lod_ready``.
        Returns False if it could not start (no model, another job runs)."""
        if self.high is None:
            self.error("open a mesh first (File > Open, or drop a file on the window)")
            return False
        high, key, options = self.high, self.high_key, self._model_options(options)
        todo = self.cache.plan(key, options)
        if todo:
            # Here, not at startup: pymeshlab's import and set-up cost a third of a second
            # (and stages read from a cache do not need it).
            init_pymeshlab_on_main_thread()

        def work(progress):
            return self.cache.run(high, key, options, progress)

        self.planned.emit(todo)
        return self.start_job("pipeline", work, self._lod_done)

    def run_pipeline_if_cached(self, options: Options) -> bool:
        """Start a run with ``options`` when the disk cache holds every stage of it (a
        restart then draws the LOD without computing anything). Returns whether it did."""
        if self.disk_cache is None or self.high is None or self.plan(options):
            return False
        return self.run_pipeline(options)

    def _lod_done(self, lod) -> None:
        self.lod = lod
        self.lod_ready.emit()

    def run_summary(self) -> str:
        """What the last run did, e.g. ``"bake; read from disk: simplify, atlas"``."""
        ran = ", ".join(self.cache.ran) or "nothing (cached)"
        if self.cache.loaded:
            ran += "; read from disk: " + ", ".join(self.cache.loaded)
        return ran

    # ------------------------------------------------------------------ lighting
    def diagonal(self) -> float:
        """The model's bounding-box diagonal, model units."""
        return float(np.linalg.norm(self.high_bounds[1] - self.high_bounds[0]))

    def lighting(self, azimuth: float, elevation: float, light_radius: float = 0.0, *, aspect: float = 1.0):
        """The camera that frames the model on its up axis in views of width / height
        ``aspect``, and the shadow-casting spot light at ``azimuth`` / ``elevation``
        degrees (relative to the camera, as :func:`~meshlab_vis.render.scene.framing`
        places its key light), of radius ``light_radius`` model units (0: a point light).
        Returns (Camera, Light)."""
        camera, key = framing(self.high_bounds, up=self.up.axis, aspect=aspect, light_azimuth=azimuth,
                              light_elevation=elevation)
        # The cone covers the ground too: framed with a margin, the views show its far
        # corners, which a cone that covers the model alone leaves lit by the fill only.
        to_ground = self.ground.V - np.asarray(key.position)
        axis = np.subtract(key.focal_point, key.position)
        cos = to_ground @ axis / (np.linalg.norm(to_ground, axis=1) * np.linalg.norm(axis))
        ground_cone = float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)).max())) * VIEWER.ground_cone_margin
        if ground_cone > key.cone_angle:
            key = replace(key, cone_angle=min(ground_cone, VIEWER.max_cone))
        return camera, key.uniform_cone(light_radius)
