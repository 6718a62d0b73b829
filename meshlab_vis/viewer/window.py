"""The viewer's main window: menus, panels, views, maps, settings.

The window holds widgets only; the state and the actions are a
:class:`~meshlab_vis.viewer.controller.ViewerController`'s (``self.controller``). State
flows one way: the panels hold the options; the window asks the controller to load a file
or run the pipeline, the controller's signals say when the model or the LOD changed, and
:meth:`MainWindow.refresh_views` turns them plus the current shading and shadow options
into what the views draw. Every error goes to the status bar and a dialog
(``quiet_errors`` keeps dialogs away in scripted runs); the window stays usable.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
from PySide6.QtCore import QPoint, QRect, QSettings, Qt, Signal
from PySide6.QtGui import QAction, QKeySequence, QPainter, QPixmap
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QHBoxLayout,
    QLabel,
    QMainWindow,
    QMessageBox,
    QScrollArea,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from meshlab_vis.defaults import VIEWER
from meshlab_vis.io.read import SUPPORTED_SUFFIXES
from meshlab_vis.pipeline.options import Options
from meshlab_vis.render.live_shadows import GROUND_COLOR
from meshlab_vis.render.materials import PhongMaterial, Surface
from meshlab_vis.render.offscreen import light_depth_image
from meshlab_vis.render.shadow_scene import SceneMesh
from meshlab_vis.viewer.controller import ViewerController
from meshlab_vis.viewer.maps import MapsTab, to_pixmap, to_qimage
from meshlab_vis.viewer.panels import DEFAULT_OPTIONS, PipelinePanel, ShadingPanel, ShadowsPanel
from meshlab_vis.viewer.techniques import default_material
from meshlab_vis.viewer.views import ViewRow

VIEW_SPECS = (("high", "Original"), ("low", "LOD"), ("mapped", "LOD + maps"))
MESH_FILTER = "Meshes (" + " ".join(f"*{s}" for s in SUPPORTED_SUFFIXES) + ")"
#: The choices of the "views:" list: how many views, and the list's text for it.
VIEW_COUNTS = ((3, "original | LOD | LOD + maps"), (2, "original | LOD"), (1, "original"))
#: The choices of the "up:" list: detected per model, or an axis.
UP_CHOICES = (("auto", None), ("x", "x"), ("y", "y"), ("z", "z"))


class MainWindow(QMainWindow):
    """The viewer window.

    Attributes
    ----------
    controller : ViewerController
        The model, the LOD, the caches and the jobs (load, pipeline, report).
    pipeline, shading, shadows : the side panels
    row : ViewRow
        The render views by key (``VIEW_SPECS``).
    maps : MapsTab

    Signals
    -------
    first_frame()
        The window drew its first frame (views included).
    loaded()
        A model finished loading and its view rendered.
    lod_ready()
        A pipeline run finished and the LOD views rendered.
    """

    first_frame = Signal()
    loaded = Signal()
    lod_ready = Signal()

    def __init__(self, *, settings: QSettings | None = None, quiet_errors: bool = False,
                 preload: bool = False, path: Path | None = None, disk_cache=None, source=None,
                 auto_run: bool = True, up: str | None = None):
        """``preload``: start loading ``path`` (None: the default model) at once, so the
        file is read while the render views (and their imports) are being built.
        ``disk_cache``: a :class:`~meshlab_vis.pipeline.disk_cache.DiskCache` for loaded
        meshes and pipeline results between runs (None: memory only): the stages it holds
        are read, not run.
        ``source``: where models come from (:class:`~meshlab_vis.viewer.controller.ModelSource`;
        None: mesh files only).
        ``auto_run``: each model that opens starts the pipeline with the panel's options
        (False: only the Run button does).
        ``up``: the models' up axis ("x", "y", "z"; None: detected for each model)."""
        super().__init__()
        self.setWindowTitle("meshlab-vis viewer")
        self.setAcceptDrops(True)
        self.settings = settings or QSettings("meshlab_vis", "viewer")
        self.quiet_errors = quiet_errors
        self.auto_run = auto_run
        #: The user picked the LOD + maps view's technique (in the panel or with
        #: ``--technique``): it then stays when a model opens, instead of the model's own
        #: default (``techniques.default_material``).
        self.shading_chosen = False
        #: The camera state this window last framed the model with (None: the user has
        #: moved it since); a resize then frames the model again for the new aspect.
        self._framed = None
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

        self.controller = ViewerController(disk_cache, self, source=source, up=up)
        self._connect_controller()
        if preload:
            # The result is queued to this thread: it is handled once the window is built.
            self.controller.open_path(path)

        self.row = ViewRow(VIEW_SPECS)
        self.first_frame_s = None
        for view in self.row.views.values():
            view.rendered.connect(self._view_rendered)
        self.view_count = QComboBox()
        for n, text in VIEW_COUNTS:
            self.view_count.addItem(text, n)
        self.depth_inset = QLabel()
        self.depth_inset.setFixedSize(VIEWER.depth_inset, VIEWER.depth_inset)
        self.depth_inset.setAlignment(Qt.AlignCenter)
        self.depth_inset.setWordWrap(True)
        self.depth_inset.setStyleSheet("border: 1px solid #888; background: #eee")
        self.depth_inset.setVisible(False)
        views_tab = QWidget()
        vl = QVBoxLayout(views_tab)
        self.up_combo = QComboBox()
        for text, axis in UP_CHOICES:
            self.up_combo.addItem(text, axis)
        self.up_combo.setCurrentIndex(max(0, self.up_combo.findData(up)))
        self.up_combo.setToolTip("the model's up axis: the camera and the key light stand on it")
        top = QHBoxLayout()
        top.addWidget(QLabel("views:"))
        top.addWidget(self.view_count)
        top.addWidget(QLabel("up:"))
        top.addWidget(self.up_combo)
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
        self.pipeline.cancel_requested.connect(self.controller.cancel_job)
        self.shading.changed.connect(self._shading_changed)
        self.shading.combo.activated.connect(self._shading_picked)
        self.up_combo.currentIndexChanged.connect(self._up_changed)
        self.row.resized.connect(self._views_resized)
        self.shadows.changed.connect(self.refresh_views)
        self.shadows.light_moved.connect(self.move_light)
        self.shadows.show_depth.toggled.connect(self._update_depth_inset)
        self.view_count.currentIndexChanged.connect(self._count_changed)
        self._restore_settings()

    def _connect_controller(self) -> None:
        """The panels and the status bar follow the controller's jobs and notices; the
        views follow its model and LOD (handled once the window is built: a job's result
        is queued to this thread)."""
        c = self.controller
        c.status.connect(lambda message, ms: self.statusBar().showMessage(message, ms))
        c.error_raised.connect(self._show_error)
        c.job_started.connect(lambda name: (self.pipeline.set_running(True),
                                            self.pipeline.show_progress(name, 0.0, "")))
        c.job_progressed.connect(self.pipeline.show_progress)
        c.job_ended.connect(lambda: self.pipeline.set_running(False))
        c.job_cancelled.connect(lambda: self.pipeline.show_progress("cancelled", 0.0, ""))
        c.planned.connect(lambda todo: self.pipeline.stage.setText(
            "to run: " + (", ".join(todo) or "nothing (all cached)")))
        c.loaded.connect(self._loaded)
        c.lod_ready.connect(self._lod_done)

    def _view_rendered(self, *_) -> None:
        if self.first_frame_s is None:
            self.first_frame_s = time.perf_counter() - self._t_start
            self.first_frame.emit()

    # ------------------------------------------------------------------ menus, settings
    def _build_menus(self) -> None:
        m = self.menuBar().addMenu("&File")
        self._action(m, "&Open...", self.open_dialog, QKeySequence.Open)
        self.recent_menu = m.addMenu("Open &Recent")
        self._action(m, "Open &default model", lambda: self.controller.open_path(None))
        m.addSeparator()
        self._action(m, "Export LOD as &OBJ + MTL...", lambda: self.export_dialog("obj"))
        self._action(m, "Export LOD as &glTF 2.0 (.glb)...", lambda: self.export_dialog("glb"))
        self._action(m, "Save &screenshot...", self.screenshot_dialog, QKeySequence("Ctrl+Shift+S"))
        self._action(m, "Save comparison &report...", self.report_dialog)
        m.addSeparator()
        self._action(m, "&Quit", self.close, QKeySequence.Quit)
        v = self.menuBar().addMenu("&View")
        self._action(v, "&Frame the model", self.frame_model, QKeySequence("F"))

    def _action(self, menu, text, slot, shortcut=None) -> QAction:
        a = QAction(text, self)
        if shortcut is not None:
            a.setShortcut(shortcut)
        a.triggered.connect(lambda *_: slot())
        menu.addAction(a)
        return a

    def recent_files(self) -> list[str]:
        """File > Open Recent's paths, newest first."""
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
            a.triggered.connect(lambda *_, p=p: self.controller.open_path(Path(p)))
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
        # The shading technique is not restored: each model opens with its maps shown
        # (``techniques.default_material``) unless the user picks another.
        try:
            self.shadows.select(str(s.value("shadows", self.shadows.key())))
        except KeyError:
            pass
        idx = self.view_count.findData(int(s.value("views", VIEWER.views)))
        self.view_count.setCurrentIndex(max(idx, 0))
        self.row.set_count(self.view_count.currentData())
        self._fill_recent()

    def save_settings(self) -> None:
        """Store the window's geometry, the panels' options and the view count."""
        s = self.settings
        s.setValue("geometry", self.saveGeometry())
        o = self.pipeline.options()
        for k in ("faces", "method", "res", "samples", "gutter"):
            s.setValue(k, getattr(o, k))
        s.setValue("shadows", self.shadows.key())
        s.setValue("shading_knobs", self.shading.all_knobs())
        s.setValue("shadows_knobs", self.shadows.all_knobs())
        s.setValue("views", self.view_count.currentData())
        s.sync()

    def closeEvent(self, event) -> None:
        self.save_settings()
        self.controller.shutdown()
        for view in self.row.views.values():
            view.close_canvas()
        super().closeEvent(event)

    def _show_error(self, message: str) -> None:
        self.statusBar().showMessage(f"error: {message}", VIEWER.error_ms)
        if not self.quiet_errors:
            QMessageBox.warning(self, "meshlab-vis", message)

    # ------------------------------------------------------------------ files
    def open_dialog(self) -> None:
        c = self.controller
        start = str(c.high_path.parent) if c.high_path else ""
        path, _ = QFileDialog.getOpenFileName(self, "Open mesh", start, MESH_FILTER)
        if path:
            c.open_path(Path(path))

    def dragEnterEvent(self, event) -> None:
        urls = event.mimeData().urls() if event.mimeData().hasUrls() else []
        if any(Path(u.toLocalFile()).suffix.lower() in SUPPORTED_SUFFIXES for u in urls):
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:
        for u in event.mimeData().urls():
            p = Path(u.toLocalFile())
            if p.suffix.lower() in SUPPORTED_SUFFIXES:
                self.controller.open_path(p)
                event.acceptProposedAction()
                return

    def _loaded(self) -> None:
        c = self.controller
        mesh, path = c.high, c.high_path
        self.setWindowTitle(f"meshlab-vis viewer: {path.name}")
        self._remember(path)
        for key in ("low", "mapped"):
            self.row.views[key].clear()
        self.row.views["high"].adopt(mesh, c.high_actor)
        if not self.shading_chosen:
            self.shading.select(default_material(mesh))
        # The LOD is made (or read from the disk cache) while the model's first frame draws.
        if self.auto_run:
            c.run_pipeline(self.pipeline.options())
        else:
            c.run_pipeline_if_cached(self.pipeline.options())
        self.refresh_views(reset_camera=True)
        if self.startup_s is None:
            self.startup_s = time.perf_counter() - self._t_start
        self.statusBar().showMessage(f"{path.name}: {mesh.n_faces:,} triangles, {c.up.axis} up ({c.up.reason})",
                                     VIEWER.result_ms)
        self.loaded.emit()

    def export_dialog(self, kind: str) -> None:
        c = self.controller
        if c.lod is None:
            c.error("nothing to export yet: run the pipeline first")
            return
        suffix = ".obj" if kind == "obj" else ".glb"
        name = (c.high_path.stem if c.high_path else "lod") + "_lod" + suffix
        path, _ = QFileDialog.getSaveFileName(self, "Export LOD", name, f"*{suffix}")
        if path:
            c.export(Path(path))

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
            self.controller.error(f"cannot write {path}")
            return path
        os.replace(tmp, path)
        self.statusBar().showMessage(f"saved {path}", VIEWER.result_ms)
        return path

    def report_dialog(self) -> None:
        c = self.controller
        if c.lod is None:
            c.error("no comparison yet: run the pipeline first")
            return
        path = QFileDialog.getExistingDirectory(self, "Save comparison report into")
        if path:
            self.save_report(Path(path))

    def save_report(self, out_dir: Path) -> bool:
        """Write the current comparison into ``out_dir`` with the pipeline panel's options
        (:meth:`ViewerController.save_report`; the controller emits ``report_saved``).
        Returns False if it could not start."""
        # The report's views render on this thread: the window waits meanwhile.
        self.setCursor(Qt.WaitCursor)
        try:
            return self.controller.save_report(out_dir, self.pipeline.options())
        finally:
            self.unsetCursor()

    # ------------------------------------------------------------------ pipeline
    def run_pipeline(self) -> bool:
        """Run the pipeline with the panel's options (False if it could not start)."""
        return self.controller.run_pipeline(self.pipeline.options())

    def _lod_done(self) -> None:
        lod = self.controller.lod
        ran = self.controller.run_summary()
        self.pipeline.show_progress("done", 1.0, f"ran {ran}")
        self.maps.show_lod(lod)
        # The original's view is unchanged by a new LOD.
        self.refresh_views(only=("low", "mapped"))
        self.statusBar().showMessage(f"LOD: {lod.low.n_faces:,} triangles, {lod.atlas.n_charts} charts; ran {ran}",
                                     VIEWER.result_ms)
        self.lod_ready.emit()

    # ------------------------------------------------------------------ views
    def _light(self):
        """The camera (framing the model in the views as they are now) and the
        shadow-casting light of the shadows panel's settings."""
        az, el = self.shadows.light_angles()
        radius = self.shadows.entry().light_radius(self.shadows.knobs(), self.controller.diagonal())
        return self.controller.lighting(az, el, radius, aspect=self.row.aspect())

    def frame_model(self) -> None:
        """Point the views' shared camera at the whole model again (View > Frame the model)."""
        if self.controller.high is None:
            return
        camera, _ = self._light()
        camera.apply(self.row.camera)
        self._framed = self.row.camera_state()
        self.row.render_all()

    def _views_resized(self) -> None:
        # The camera the window set (not one the user has moved) frames the model for the
        # views' new shape.
        if self._framed is not None and self._framed == self.row.camera_state():
            self.frame_model()

    def _count_changed(self, *_) -> None:
        self.row.set_count(self.view_count.currentData())

    def _up_changed(self, *_) -> None:
        c = self.controller
        c.set_up(self.up_combo.currentData())
        if c.high is not None:
            self.refresh_views(reset_camera=True)
            self.statusBar().showMessage(f"{c.up.axis} up ({c.up.reason})", VIEWER.result_ms)

    def choose_technique(self, key: str) -> None:
        """Show ``key`` in the LOD + maps view, for this model and the next ones."""
        self.shading.select(key)
        self.shading_chosen = True

    def _shading_picked(self, *_) -> None:
        self.shading_chosen = True

    def _shading_changed(self) -> None:
        if self.controller.lod is not None:
            self.refresh_views(only=("mapped",))

    def refresh_views(self, *_, reset_camera: bool = False, only=None) -> None:
        """Rebuild what the views draw from the model, the LOD and the panels."""
        c = self.controller
        if c.high is None:
            return
        camera, light = self._light()
        diagonal = c.diagonal()
        shadow_entry, shadow_knobs = self.shadows.entry(), self.shadows.knobs()
        material_entry = self.shading.entry()
        own = shadow_entry.own_material
        notes = []
        if own:
            notes.append(f"{shadow_entry.label} draw their own flat material: the shading technique is not shown.")
        if shadow_entry.key == "area_light":
            notes.append("each light sample renders its own shadow map: slow on a software renderer.")
        self.shadows.note.setText(" ".join(notes))
        ground_item = (c.ground, PhongMaterial(Surface(color=GROUND_COLOR, specular=0.0)),
                       SceneMesh("ground", c.ground, GROUND_COLOR, casts=False))
        plan = {"high": (c.high, PhongMaterial())}
        if c.lod is not None:
            plan["low"] = (c.lod.low, PhongMaterial())
            try:
                plan["mapped"] = (c.lod.low, PhongMaterial() if own else
                                  material_entry.build(c.lod, self.shading.knobs()))
            except Exception as exc:
                c.error(f"{material_entry.label}: {exc}")
                plan["mapped"] = (c.lod.low, PhongMaterial())
        for key, (mesh, material) in plan.items():
            if only is not None and key not in only:
                continue
            view = self.row.views[key]
            items = [(mesh, material, SceneMesh("model", mesh)), ground_item]
            try:
                view.show_scene(items, shadow_entry.build(shadow_knobs, diagonal), light,
                                camera=camera if reset_camera else None)
            except Exception as exc:
                c.error(f"{shadow_entry.label} on the {view.title} view: {exc}")
            if reset_camera:
                self._framed = self.row.camera_state()
            reset_camera = False  # the camera is shared: set it once
        self.row.render_all(only)
        self._update_depth_inset()

    def move_light(self) -> None:
        """Move every view's light to the shadows panel's angles (shadows follow)."""
        if self.controller.high is None:
            return
        _, light = self._light()
        for view in self.row.views.values():
            try:
                view.move_light(light)
            except Exception as exc:
                self.controller.error(f"moving the light: {exc}")
        self.row.render_all()
        self._update_depth_inset()

    def _update_depth_inset(self, *_) -> None:
        c = self.controller
        show = self.shadows.show_depth.isChecked()
        self.depth_inset.setVisible(show)
        if not show or c.high is None:
            return
        entry = self.shadows.entry()
        if entry.why_no_depth_map:
            self.depth_inset.setPixmap(QPixmap())
            self.depth_inset.setText(entry.why_no_depth_map)
            return

        _, light = self._light()
        model = c.lod.low if c.lod is not None else c.high
        depth = light_depth_image([model, c.ground], light, VIEWER.depth_inset)
        grey = np.round(depth * 255).astype(np.uint8)
        self.depth_inset.setPixmap(to_pixmap(np.repeat(grey[..., None], 3, axis=2)))
        self.depth_inset.setToolTip(
            "Depth seen from the light's camera (the view the shadow-map baker renders), drawn again "
            "here: VTK keeps the baker's own map in a GPU texture its Python wrapping does not expose.")
