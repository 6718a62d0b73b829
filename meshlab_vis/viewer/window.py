"""The viewer's main window: files, panels, views, maps, settings.

State flows one way: the panels hold the options; a file load or a pipeline run happens
in a :class:`~meshlab_vis.viewer.worker.Job`; results land in ``self.high`` and
``self.lod``; :meth:`MainWindow.refresh_views` turns them plus the current shading and
shadow options into what the views draw. Every error goes to the status bar and a
dialog (``quiet_errors`` keeps dialogs away in scripted runs); the window stays usable.
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import numpy as np
from PySide6.QtCore import QPoint, QRect, QSettings, Qt, Signal
from PySide6.QtGui import QAction, QImage, QKeySequence, QPainter, QPixmap
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QGridLayout,
    QHBoxLayout,
    QLabel,
    QMainWindow,
    QMessageBox,
    QScrollArea,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from data_gen import default_model_path
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.commands.inputs import load_input
from meshlab_vis.defaults import VIEWER
from meshlab_vis.errors import MeshlabVisError, OutputError
from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.io.gltf import write_glb
from meshlab_vis.io.obj import write_obj_bundle
from meshlab_vis.io.read import SUPPORTED_SUFFIXES
from meshlab_vis.pipeline.cache import StageCache
from meshlab_vis.pipeline.comparison import render_comparison
from meshlab_vis.pipeline.demo import comparison_result
from meshlab_vis.pipeline.options import Options
from meshlab_vis.progress import Progress
from meshlab_vis.render.live_shadows import GROUND_COLOR, ground_plane
from meshlab_vis.render.materials import PhongMaterial, Surface
from meshlab_vis.render.offscreen import light_depth_image
from meshlab_vis.render.scene import framing, make_actor
from meshlab_vis.render.shadow_scene import SceneMesh
from meshlab_vis.report.demo import write_demo
from meshlab_vis.report.figures import (
    coverage_image,
    downsample,
    height_map_image,
    normal_map_image,
    uv_distortion_image,
)
from meshlab_vis.viewer.panels import DEFAULT_OPTIONS, PipelinePanel, ShadingPanel, ShadowsPanel
from meshlab_vis.viewer.views import ViewRow
from meshlab_vis.viewer.worker import Job

VIEW_SPECS = (("high", "Original"), ("low", "LOD"), ("mapped", "LOD + maps"))
MESH_FILTER = "Meshes (" + " ".join(f"*{s}" for s in SUPPORTED_SUFFIXES) + ")"


def _file_key(path) -> tuple:
    """What identifies a file's contents for the caches: resolved path, mtime, size."""
    st = os.stat(path)
    return (str(Path(path).resolve()), st.st_mtime_ns, st.st_size)


def to_qimage(image: np.ndarray) -> QImage:
    """A QImage (own copy) of an (h, w, 3) uint8 image, row 0 at the top."""
    img = np.ascontiguousarray(image[..., :3])
    h, w, _ = img.shape
    return QImage(img.data, w, h, 3 * w, QImage.Format_RGB888).copy()


def to_pixmap(image: np.ndarray) -> QPixmap:
    """A QPixmap of an (h, w, 3) uint8 image, row 0 at the top."""
    return QPixmap.fromImage(to_qimage(image))


class MapsTab(QWidget):
    """The UV layout (coloured by stretch) and the baked maps as images."""

    NAMES = (("uv", "UV layout: L2 stretch (dark = none, bright = 2x or more)"), ("normal", "tangent-space normal map"),
             ("height", "height map"), ("coverage", "coverage (red: missed rays)"))

    def __init__(self, parent=None):
        super().__init__(parent)
        inner = QWidget()
        grid = QGridLayout(inner)
        self.labels = {}
        for i, (key, title) in enumerate(self.NAMES):
            box = QVBoxLayout()
            box.addWidget(QLabel(title))
            label = QLabel("run the pipeline to see this map")
            label.setAlignment(Qt.AlignCenter)
            label.setMinimumSize(256, 256)
            box.addWidget(label, 1)
            self.labels[key] = label
            grid.addLayout(box, i // 2, i % 2)
        self.summary = QLabel("")
        grid.addWidget(self.summary, 2, 0, 1, 2)
        scroll = QScrollArea()
        scroll.setWidget(inner)
        scroll.setWidgetResizable(True)
        lay = QVBoxLayout(self)
        lay.addWidget(scroll)
        self._pending = None  # a LOD whose maps are still to be drawn

    def show_lod(self, lod) -> None:
        """Show ``lod``'s maps, when the tab is on screen (building the pictures costs
        the better part of a second, more than the LOD views' first frames)."""
        self._pending = lod
        if self.isVisible():
            self._draw()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        self._draw()

    def _draw(self) -> None:
        lod, self._pending = self._pending, None
        if lod is None:
            return

        side = VIEWER.map_preview
        images = {
            "uv": uv_distortion_image(lod.low, min(side, lod.bake.normal_ts.shape[0])),
            "normal": normal_map_image(lod.bake.normal_ts),
            "height": height_map_image(lod.bake.height),
            "coverage": coverage_image(lod.bake.coverage, lod.bake.miss),
        }
        for key, img in images.items():
            self.labels[key].setPixmap(to_pixmap(downsample(img, side)))
        self.summary.setText(
            f"{lod.atlas.n_charts} charts ({lod.atlas.method}), {lod.bake.normal_ts.shape[0]} px maps, "
            f"Hausdorff max {lod.hausdorff.max:.4g}")


_MAIN_THREAD_MESHSET = []


def init_pymeshlab_on_main_thread() -> None:
    """Create pymeshlab's process-wide state on the main thread.

    Its first ``MeshSet`` sets up static state that the process frees at exit; set up on
    a worker thread (the pipeline's simplification), that state lives in the thread's
    heap and glibc aborts at exit ("malloc_consolidate(): unaligned fastbin chunk").
    """
    if not _MAIN_THREAD_MESHSET:
        import pymeshlab

        _MAIN_THREAD_MESHSET.append(pymeshlab.MeshSet())


class MainWindow(QMainWindow):
    """The viewer window.

    Signals
    -------
    first_frame()
        The window drew its first frame (views included).
    loaded()
        A model finished loading and its view rendered.
    lod_ready()
        A pipeline run finished and the LOD views rendered.
    report_saved(directory)
        A comparison report was written.
    job_failed(message), job_cancelled()
    """

    first_frame = Signal()
    loaded = Signal()
    lod_ready = Signal()
    report_saved = Signal(object)
    job_failed = Signal(str)
    job_cancelled = Signal()

    def __init__(self, *, settings: QSettings | None = None, quiet_errors: bool = False,
                 preload: bool = False, path: Path | None = None, disk_cache=None):
        """``preload``: start loading ``path`` (None: the default model) at once, so the
        file is read while the render views (and their imports) are being built.
        ``disk_cache``: a :class:`~meshlab_vis.viewer.disk_cache.DiskCache` for loaded
        meshes and pipeline results between runs (None: memory only). When it holds every
        stage for the pipeline options, the LOD views are drawn as soon as a model loads."""
        super().__init__()
        self.setWindowTitle("meshlab-vis viewer")
        self.setAcceptDrops(True)
        self.settings = settings or QSettings("meshlab_vis", "viewer")
        self.quiet_errors = quiet_errors
        self.disk_cache = disk_cache
        self.cache = StageCache(disk=disk_cache)
        self.high = None
        self.high_path: Path | None = None
        self.high_key = None
        self.high_bounds = None  # (2, 3): the model's bounding-box corners
        self.lod = None
        self.job: Job | None = None
        self.errors: list[str] = []
        self.startup_s = None
        self._t_start = time.perf_counter()

        self.pipeline = PipelinePanel()
        self.shading = ShadingPanel()
        self.shadows = ShadowsPanel()
        side = QWidget()
        side_lay = QVBoxLayout(side)
        for panel in (self.pipeline, self.shading, self.shadows):
            side_lay.addWidget(panel)
        side_lay.addStretch(1)
        side_scroll = QScrollArea()
        side_scroll.setWidget(side)
        side_scroll.setWidgetResizable(True)
        # A fixed width: panel texts that change (notes, stage names) must not resize the views.
        side_scroll.setFixedWidth(370)
        if preload:
            # The result is queued to this thread: it is handled once the window is built.
            self.open_path(path)

        self.row = ViewRow(VIEW_SPECS)
        self.first_frame_s = None
        for view in self.row.views.values():
            view.rendered.connect(self._view_rendered)
        self.view_count = QComboBox()
        for n, text in ((3, "original | LOD | LOD + maps"), (2, "original | LOD"), (1, "original")):
            self.view_count.addItem(text, n)
        self.depth_inset = QLabel()
        self.depth_inset.setFixedSize(VIEWER.depth_inset, VIEWER.depth_inset)
        self.depth_inset.setAlignment(Qt.AlignCenter)
        self.depth_inset.setWordWrap(True)
        self.depth_inset.setStyleSheet("border: 1px solid #888; background: #eee")
        self.depth_inset.setVisible(False)
        views_tab = QWidget()
        vl = QVBoxLayout(views_tab)
        top = QHBoxLayout()
        top.addWidget(QLabel("views:"))
        top.addWidget(self.view_count)
        top.addStretch(1)
        vl.addLayout(top)
        body = QHBoxLayout()
        body.addWidget(self.row, 1)
        body.addWidget(self.depth_inset, 0, Qt.AlignTop)
        vl.addLayout(body, 1)
        self.maps = MapsTab()
        self.tabs = QTabWidget()
        self.tabs.addTab(views_tab, "Views")
        self.tabs.addTab(self.maps, "UV layout and maps")
        central = QWidget()
        cl = QHBoxLayout(central)
        cl.addWidget(side_scroll)
        cl.addWidget(self.tabs, 1)
        self.setCentralWidget(central)
        self._build_menus()

        self.pipeline.run_requested.connect(self.run_pipeline)
        self.pipeline.cancel_requested.connect(self.cancel_job)
        self.shading.changed.connect(self._shading_changed)
        self.shadows.changed.connect(self.refresh_views)
        self.shadows.light_moved.connect(self.move_light)
        self.shadows.show_depth.toggled.connect(self._update_depth_inset)
        self.view_count.currentIndexChanged.connect(lambda *_: self.row.set_count(self.view_count.currentData()))
        self._restore_settings()

    def _view_rendered(self, *_) -> None:
        if self.first_frame_s is None:
            self.first_frame_s = time.perf_counter() - self._t_start
            self.first_frame.emit()

    # ------------------------------------------------------------------ menus, settings
    def _build_menus(self) -> None:
        m = self.menuBar().addMenu("&File")
        self._action(m, "&Open...", self.open_dialog, QKeySequence.Open)
        self.recent_menu = m.addMenu("Open &Recent")
        self._action(m, "Open &default model", lambda: self.open_path(None))
        m.addSeparator()
        self._action(m, "Export LOD as &OBJ + MTL...", lambda: self.export_dialog("obj"))
        self._action(m, "Export LOD as &glTF 2.0 (.glb)...", lambda: self.export_dialog("glb"))
        self._action(m, "Save &screenshot...", self.screenshot_dialog, QKeySequence("Ctrl+Shift+S"))
        self._action(m, "Save comparison &report...", self.report_dialog)
        m.addSeparator()
        self._action(m, "&Quit", self.close, QKeySequence.Quit)

    def _action(self, menu, text, slot, shortcut=None) -> QAction:
        a = QAction(text, self)
        if shortcut is not None:
            a.setShortcut(shortcut)
        a.triggered.connect(lambda *_: slot())
        menu.addAction(a)
        return a

    def recent_files(self) -> list[str]:
        value = self.settings.value("recent", [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in (value or [])]

    def _remember(self, path: Path) -> None:
        recent = [str(path)] + [p for p in self.recent_files() if p != str(path)]
        self.settings.setValue("recent", recent[: VIEWER.recent_files])
        self._fill_recent()

    def _fill_recent(self) -> None:
        self.recent_menu.clear()
        for p in self.recent_files():
            a = QAction(p, self)
            a.triggered.connect(lambda *_, p=p: self.open_path(Path(p)))
            self.recent_menu.addAction(a)
        self.recent_menu.setEnabled(bool(self.recent_files()))

    def _restore_settings(self) -> None:
        s = self.settings
        geom = s.value("geometry")
        if geom is None or not self.restoreGeometry(geom):
            self.resize(VIEWER.window_width, VIEWER.window_height)
        o = DEFAULT_OPTIONS
        self.pipeline.set_options(Options(
            faces=int(s.value("faces", o.faces)), method=str(s.value("method", o.method)),
            res=int(s.value("res", o.res)), samples=int(s.value("samples", o.samples)),
            gutter=int(s.value("gutter", o.gutter))))
        for panel, name in ((self.shading, "shading"), (self.shadows, "shadows")):
            knobs = s.value(f"{name}_knobs")
            if isinstance(knobs, dict):
                panel.set_all_knobs(knobs)
            try:
                panel.select(str(s.value(name, panel.key())))
            except KeyError:
                pass
        idx = self.view_count.findData(int(s.value("views", 3)))
        self.view_count.setCurrentIndex(max(idx, 0))
        self.row.set_count(self.view_count.currentData())
        self._fill_recent()

    def save_settings(self) -> None:
        s = self.settings
        s.setValue("geometry", self.saveGeometry())
        o = self.pipeline.options()
        for k in ("faces", "method", "res", "samples", "gutter"):
            s.setValue(k, getattr(o, k))
        s.setValue("shading", self.shading.key())
        s.setValue("shadows", self.shadows.key())
        s.setValue("shading_knobs", self.shading.all_knobs())
        s.setValue("shadows_knobs", self.shadows.all_knobs())
        s.setValue("views", self.view_count.currentData())
        s.sync()

    def closeEvent(self, event) -> None:
        self.save_settings()
        if self.job is not None:
            self.job.cancel()
            self.job.wait(10_000)
        for view in self.row.views.values():
            view.close_canvas()
        super().closeEvent(event)

    # ------------------------------------------------------------------ errors, jobs
    def error(self, message: str) -> None:
        """Show an error in the status bar (and a dialog unless ``quiet_errors``)."""
        self.errors.append(message)
        self.statusBar().showMessage(f"error: {message}", 15_000)
        if not self.quiet_errors:
            QMessageBox.warning(self, "meshlab-vis", message)

    def start_job(self, name: str, fn, on_success) -> bool:
        if self.job is not None:
            self.statusBar().showMessage(f"busy: {self.job.name} is running (cancel it first)", 5000)
            return False
        job = Job(name, fn, self)
        self.job = job
        self.pipeline.set_running(True)
        self.pipeline.show_progress(name, 0.0, "")
        job.progressed.connect(self.pipeline.show_progress)
        # The window is free for the next job as soon as this one has answered, before its
        # thread has wound down (a handler may start the next job right away).
        job.succeeded.connect(lambda result: (self._release(job), on_success(result)))
        job.failed.connect(lambda message: (self._release(job), self._job_failed(message)))
        job.cancelled.connect(lambda: (self._release(job), self._job_cancelled()))
        job.finished.connect(lambda: (self._release(job), job.deleteLater()))
        self.statusBar().showMessage(f"{name}...")
        job.start()
        return True

    def _release(self, job: Job) -> None:
        if self.job is job:
            self.job = None
            self.pipeline.set_running(False)

    def _job_failed(self, message: str) -> None:
        self.error(message)
        self.job_failed.emit(message)

    def _job_cancelled(self) -> None:
        self.statusBar().showMessage("cancelled", 5000)
        self.pipeline.show_progress("cancelled", 0.0, "")
        self.job_cancelled.emit()

    def cancel_job(self) -> None:
        if self.job is not None:
            self.job.cancel()
            self.statusBar().showMessage(f"cancelling {self.job.name}...")

    # ------------------------------------------------------------------ files
    def open_dialog(self) -> None:
        start = str(self.high_path.parent) if self.high_path else ""
        path, _ = QFileDialog.getOpenFileName(self, "Open mesh", start, MESH_FILTER)
        if path:
            self.open_path(Path(path))

    def dragEnterEvent(self, event) -> None:
        urls = event.mimeData().urls() if event.mimeData().hasUrls() else []
        if any(Path(u.toLocalFile()).suffix.lower() in SUPPORTED_SUFFIXES for u in urls):
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:
        for u in event.mimeData().urls():
            p = Path(u.toLocalFile())
            if p.suffix.lower() in SUPPORTED_SUFFIXES:
                self.open_path(p)
                event.acceptProposedAction()
                return

    def open_path(self, path: Path | None) -> bool:
        """Load ``path`` (None: the built-in default model) in the background."""

        if path is None:
            if not default_model_path().exists():
                init_pymeshlab_on_main_thread()  # building the default model uses pymeshlab

        disk = self.disk_cache

        def load(progress):
            with progress.stage("load", str(path) if path else "default model"):
                real = path
                if real is None:
                    real = default_model_path()
                key = _file_key(real) if os.path.exists(real) else None
                mesh = disk.get_mesh(key) if disk is not None and key is not None else None
                fresh = mesh is None
                if fresh:
                    mesh, real = load_input(path, progress)
                    if mesh.N is None:
                        mesh = mesh.replace(N=vertex_normals(mesh.V, mesh.F))
                    key = _file_key(real)
                # Built here, off the window's thread: the actor (its VTK copy of the
                # arrays) and the bounds (all the views' framing and ground need).
                actor = make_actor(mesh, PhongMaterial())
                bounds = np.array([mesh.V.min(axis=0), mesh.V.max(axis=0)])
            if fresh and disk is not None:
                # Written meanwhile: the window shows the model without waiting for it.
                threading.Thread(target=disk.put_mesh, args=(key, mesh), name="mesh cache").start()
            return mesh, Path(real), key, actor, bounds

        return self.start_job("load", load, self._loaded)

    def _loaded(self, result) -> None:
        mesh, path, key, actor, bounds = result
        self.high, self.high_path, self.high_key, self.high_bounds = mesh, path, key, bounds
        self.lod = None
        self.setWindowTitle(f"meshlab-vis viewer: {path.name}")
        self._remember(path)
        for key_ in ("low", "mapped"):
            self.row.views[key_].clear()
        self.row.views["high"].adopt(mesh, actor)
        if self.disk_cache is not None and not self.cache.plan(key, self.pipeline.options()):
            # Every stage is on disk: the LOD is read while the model's first frame draws.
            self.run_pipeline()
        self.refresh_views(reset_camera=True)
        if self.startup_s is None:
            self.startup_s = time.perf_counter() - self._t_start
        self.statusBar().showMessage(f"{path.name}: {mesh.n_faces:,} triangles", 10_000)
        self.loaded.emit()

    def export_dialog(self, kind: str) -> None:
        if self.lod is None:
            self.error("nothing to export yet: run the pipeline first")
            return
        suffix = ".obj" if kind == "obj" else ".glb"
        name = (self.high_path.stem if self.high_path else "lod") + "_lod" + suffix
        path, _ = QFileDialog.getSaveFileName(self, "Export LOD", name, f"*{suffix}")
        if path:
            self.export(Path(path))

    def export(self, path: Path) -> list[Path]:
        """Write the LOD and its normal map: ``.obj`` (+ ``.mtl`` + PNG) or ``.glb``."""
        try:
            if self.lod is None:
                raise OutputError("nothing to export yet: run the pipeline first")
            if self.high_path is not None and path.resolve() == self.high_path.resolve():
                raise OutputError(f"{path}: that is the input file; choose another name")
            rgb = encode_normals(self.lod.bake.normal_ts)
            if path.suffix.lower() == ".glb":
                written = [write_glb(path, self.lod.low, rgb)]
            else:
                written = write_obj_bundle(path, self.lod.low, rgb)
        except MeshlabVisError as exc:
            self.error(str(exc))
            return []
        self.statusBar().showMessage("exported " + ", ".join(p.name for p in written), 10_000)
        return written

    def screenshot_dialog(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Save screenshot", "viewer.png", "*.png")
        if path:
            self.save_screenshot(Path(path))

    def save_screenshot(self, path: Path) -> Path:
        """Grab the whole window (views included) into a PNG, atomically.

        Qt's grab draws the widgets but not the native render windows: each view's own
        frame is drawn over its place.
        """
        image = self.grab().toImage()
        painter = QPainter(image)
        try:
            for view in self.row.views.values():
                if view.isVisible():
                    place = QRect(view.canvas.mapTo(self, QPoint(0, 0)), view.canvas.size())
                    painter.drawImage(place, to_qimage(view.image()))
        finally:
            painter.end()
        tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
        if not image.save(str(tmp), "PNG"):
            self.error(f"cannot write {path}")
            return path
        os.replace(tmp, path)
        self.statusBar().showMessage(f"saved {path}", 10_000)
        return path

    def report_dialog(self) -> None:
        if self.lod is None:
            self.error("no comparison yet: run the pipeline first")
            return
        path = QFileDialog.getExistingDirectory(self, "Save comparison report into")
        if path:
            self.save_report(Path(path))

    def save_report(self, out_dir: Path) -> bool:
        """Write the current comparison as ``meshlab-vis demo`` would, into ``out_dir``.

        The three views are rendered off-screen as the batch report renders them (one
        camera and light, the report's size) on this thread, which owns the OpenGL
        contexts; the comparison and the files are made in the background.
        Emits ``report_saved(out_dir)`` when done. Returns False if it could not start.
        """
        if self.lod is None:
            self.error("no comparison yet: run the pipeline first")
            return False
        if self.job is not None:
            self.statusBar().showMessage(f"busy: {self.job.name} is running (cancel it first)", 5000)
            return False
        o = self.pipeline.options()
        options = Options(faces=o.faces, res=o.res, samples=o.samples, gutter=o.gutter)
        high, lod, input_path = self.high, self.lod, self.high_path
        rendering = Progress(stream=None)
        self.statusBar().showMessage("rendering the report's views...")
        self.setCursor(Qt.WaitCursor)
        try:
            views = render_comparison(high, lod.low, lod.bake, size=options.view_size, repeats=options.frame_repeats,
                                      shadows=options.shadows, progress=rendering)
        except MeshlabVisError as exc:
            self.error(str(exc))
            return False
        finally:
            self.unsetCursor()

        def work(progress):
            progress.timings.update(rendering.timings)
            result = comparison_result(options, input_path, high, lod, views, progress)
            with progress.stage("write", str(out_dir)):
                return write_demo(result, out_dir)

        def done(directory):
            self.statusBar().showMessage(f"report saved in {directory}", 10_000)
            self.report_saved.emit(Path(directory))

        return self.start_job("report", work, done)

    # ------------------------------------------------------------------ pipeline
    def run_pipeline(self) -> bool:
        if self.high is None:
            self.error("open a mesh first (File > Open, or drop a file on the window)")
            return False
        options = self.pipeline.options()
        high, key = self.high, self.high_key
        todo = self.cache.plan(key, options)
        if todo:
            # Here, not at startup: pymeshlab's import and set-up cost a third of a second
            # (and stages read from a cache do not need it).
            init_pymeshlab_on_main_thread()

        def work(progress):
            return self.cache.run(high, key, options, progress)

        self.pipeline.stage.setText("to run: " + (", ".join(todo) or "nothing (all cached)"))
        return self.start_job("pipeline", work, self._lod_done)

    def _lod_done(self, lod) -> None:
        self.lod = lod
        ran = ", ".join(self.cache.ran) or "nothing (cached)"
        if self.cache.loaded:
            ran += "; read from disk: " + ", ".join(self.cache.loaded)
        self.pipeline.show_progress("done", 1.0, f"ran {ran}")
        self.maps.show_lod(lod)
        # The original's view is unchanged by a new LOD.
        self.refresh_views(only=("low", "mapped"))
        self.statusBar().showMessage(f"LOD: {lod.low.n_faces:,} triangles, {lod.atlas.n_charts} charts; ran {ran}", 10_000)
        self.lod_ready.emit()

    # ------------------------------------------------------------------ views
    def _key_light(self):
        az, el = self.shadows.light_angles()
        return framing(self.high_bounds, light_azimuth=az, light_elevation=el)

    def _diagonal(self) -> float:
        return float(np.linalg.norm(self.high_bounds[1] - self.high_bounds[0]))

    def _light(self):
        entry = self.shadows.entry()
        camera, key = self._key_light()
        return camera, key.uniform_cone(entry.light_radius(self.shadows.knobs(), self._diagonal()))

    def _shading_changed(self) -> None:
        if self.lod is not None:
            self.refresh_views(only=("mapped",))

    def refresh_views(self, *_, reset_camera: bool = False, only=None) -> None:
        """Rebuild what the views draw from the model, the LOD and the panels."""
        if self.high is None:
            return
        if not hasattr(self, "_ground") or self._ground[0] is not self.high:
            self._ground = (self.high, ground_plane(self.high_bounds))
        ground = self._ground[1]
        camera, light = self._light()
        diagonal = self._diagonal()
        shadow_entry, shadow_knobs = self.shadows.entry(), self.shadows.knobs()
        material_entry = self.shading.entry()
        own = shadow_entry.own_material
        notes = []
        if own:
            notes.append(f"{shadow_entry.label} draw their own flat material: the shading technique is not shown.")
        if shadow_entry.key == "area_light":
            notes.append("each light sample renders its own shadow map: slow on a software renderer.")
        self.shadows.note.setText(" ".join(notes))
        ground_item = (ground, PhongMaterial(Surface(color=GROUND_COLOR, specular=0.0)),
                       SceneMesh("ground", ground, GROUND_COLOR, casts=False))
        plan = {"high": (self.high, PhongMaterial())}
        if self.lod is not None:
            plan["low"] = (self.lod.low, PhongMaterial())
            try:
                plan["mapped"] = (self.lod.low, PhongMaterial() if own else
                                  material_entry.build(self.lod, self.shading.knobs()))
            except Exception as exc:
                self.error(f"{material_entry.label}: {exc}")
                plan["mapped"] = (self.lod.low, PhongMaterial())
        for key, (mesh, material) in plan.items():
            if only is not None and key not in only:
                continue
            view = self.row.views[key]
            items = [(mesh, material, SceneMesh("model", mesh)), ground_item]
            try:
                view.show_scene(items, shadow_entry.build(shadow_knobs, diagonal), light,
                                camera=camera if reset_camera else None)
            except Exception as exc:
                self.error(f"{shadow_entry.label} on the {view.title} view: {exc}")
            reset_camera = False  # the camera is shared: set it once
        self.row.render_all(only)
        self._update_depth_inset()

    def move_light(self) -> None:
        if self.high is None:
            return
        _, light = self._light()
        for view in self.row.views.values():
            try:
                view.move_light(light)
            except Exception as exc:
                self.error(f"moving the light: {exc}")
        self.row.render_all()
        self._update_depth_inset()

    def _update_depth_inset(self, *_) -> None:
        show = self.shadows.show_depth.isChecked()
        self.depth_inset.setVisible(show)
        if not show or self.high is None:
            return
        entry = self.shadows.entry()
        if entry.why_no_depth_map:
            self.depth_inset.setPixmap(QPixmap())
            self.depth_inset.setText(entry.why_no_depth_map)
            return

        _, light = self._light()
        model = self.lod.low if self.lod is not None else self.high
        depth = light_depth_image([model, self._ground[1]], light, VIEWER.depth_inset)
        grey = np.round(depth * 255).astype(np.uint8)
        self.depth_inset.setPixmap(to_pixmap(np.repeat(grey[..., None], 3, axis=2)))
        self.depth_inset.setToolTip(
            "Depth seen from the light's camera (the view the shadow-map baker renders), drawn again "
            "here: VTK keeps the baker's own map in a GPU texture its Python wrapping does not expose.")
