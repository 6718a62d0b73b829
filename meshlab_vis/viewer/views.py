"""Render views: native VTK render widgets with a title, triangle count and frame time, and
a row of them sharing one camera.

Each view is VTK's own ``QVTKRenderWindowInteractor``: a native child window that VTK
draws into and swaps itself. pyvistaqt's ``QtInteractor`` is a ``QOpenGLWidget``, and Qt
draws a window holding OpenGL widgets again as a whole (every view's texture and the rest
of the window) for each new frame of any view: on llvmpipe that took longer than the two
LOD frames of a drag themselves (``benchmarks/bench_viewer.py``).

Linked cameras: every view's renderer uses the same ``vtkCamera``. After a view redraws
with a camera that differs from the last one propagated, the other cheap views (LODs)
redraw at once and the expensive ones (the full-resolution mesh) redraw once the camera
has been still for ``VIEWER.linked_redraw_ms``, so dragging in an LOD view stays fluid.
"""

from __future__ import annotations

import time

import numpy as np
from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtWidgets import QHBoxLayout, QLabel, QSizePolicy, QVBoxLayout, QWidget
from vtkmodules.qt.QVTKRenderWindowInteractor import QVTKRenderWindowInteractor

from meshlab_vis.defaults import VIEWER
from meshlab_vis.render import _vtk
from meshlab_vis.render.live_shadows import LiveShadows, reset_actor
from meshlab_vis.render.readback import read_buffer
from meshlab_vis.render.scene import make_actor
from meshlab_vis.render.shadows import NoShadows

#: Views with more triangles than this redraw only when the linked camera rests
#: (``VIEWER.cheap_triangles``).
CHEAP_TRIANGLES = VIEWER.cheap_triangles


class Canvas(QVTKRenderWindowInteractor):
    """One native render window: left drag rotates, middle pans, right drag and the wheel
    zoom (VTK's trackball camera). VTK's one-letter shortcuts (``w`` wireframe, ``3``
    stereo, ``e``/``q`` exit, ...) are left out: they would change one view of a
    comparison behind the panels' back."""

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self.renderer = _vtk.vtkRenderer()
        # Before any frame: a renderer without lights would make itself a headlight.
        self.renderer.SetAutomaticLightCreation(False)
        self.renderer.SetBackground(1.0, 1.0, 1.0)
        self.window = self.GetRenderWindow()
        self.window.SetMultiSamples(VIEWER.multi_samples)
        # Stencil shadow volumes need a stencil buffer, which must exist before the first frame.
        self.window.SetStencilCapable(True)
        self.window.AddRenderer(self.renderer)
        self.window.GetInteractor().SetInteractorStyle(_vtk.vtkInteractorStyleTrackballCamera())
        self.Initialize()

    def keyPressEvent(self, ev) -> None:
        QWidget.keyPressEvent(self, ev)

    def keyReleaseEvent(self, ev) -> None:
        QWidget.keyReleaseEvent(self, ev)


class RenderView(QWidget):
    """One titled render view.

    Attributes
    ----------
    frame_times : list of float
        Seconds of the last 50 frames drawn (render start to the frame on screen: the
        buffer swap and the GPU finished), newest last.
    frames : int
        Frames drawn so far.
    """

    rendered = Signal(object)

    def __init__(self, key: str, title: str, parent: QWidget | None = None):
        super().__init__(parent)
        self.key = key
        self.title = title
        self.triangles = 0
        self.frame_times: list[float] = []
        self.frames = 0
        self.live = None  # LiveShadows on this view's renderer
        self.actors: dict = {}  # id(mesh) -> (mesh, actor), reused across rebuilds
        self.header = QLabel(title)
        self.header.setStyleSheet("font-weight: bold")
        self.info = QLabel("no model")
        # Changing frame times must not change the view's width: the label may be cut.
        self.info.setSizePolicy(QSizePolicy.Ignored, QSizePolicy.Preferred)
        self.info.setAlignment(Qt.AlignRight | Qt.AlignVCenter)
        self.canvas = Canvas(self)
        self.canvas.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
        self.renderer = self.canvas.renderer
        self.window = self.canvas.window
        self._t0 = 0.0
        self.window.AddObserver(_vtk.vtkCommand.StartEvent, self._frame_start)
        self.window.AddObserver(_vtk.vtkCommand.EndEvent, self._frame_end)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(2, 2, 2, 2)
        head = QHBoxLayout()
        head.addWidget(self.header)
        head.addWidget(self.info, 1)
        lay.addLayout(head)
        lay.addWidget(self.canvas, 1)

    # -- frames
    def _frame_start(self, *_):
        self._t0 = time.perf_counter()

    def _frame_end(self, *_):
        # Wait for the GPU so the time is the frame's, not the time to queue it.
        self.window.WaitForCompletion()
        dt = time.perf_counter() - self._t0
        self.frames += 1
        self.frame_times.append(dt)
        del self.frame_times[:-50]
        self._update_info()
        self.rendered.emit(self)

    def _update_info(self) -> None:
        text = f"{self.triangles:,} triangles" if self.triangles else "no model"
        if self.frame_times and self.triangles:
            dt = self.frame_times[-1]
            text += f" | frame {dt * 1000:.0f} ms ({1.0 / max(dt, 1e-9):.1f} fps)"
        self.info.setText(text)

    def render(self) -> None:
        """Draw one frame now (synchronously), if the view is on screen.

        ``isVisible`` is the test: a render window embedded in a Qt widget never reports
        itself mapped (``GetMapped()`` stays 0), so that test skipped every redraw.
        """
        if self.isVisible():
            self.window.Render()

    def image(self) -> np.ndarray:
        """A fresh frame, (h, w, 3) uint8, top row first.

        The frame is drawn again without swapping buffers and read from the back buffer
        (after a swap, the back buffer of an on-screen window is undefined).
        """
        return read_buffer(self.window, rerender=True)

    def close_canvas(self) -> None:
        """Release the render window (before the widget goes away)."""
        self.detach()
        self.canvas.Finalize()

    # -- scene
    def clear(self) -> None:
        self.detach()
        self.renderer.RemoveAllViewProps()
        self.actors.clear()
        self.triangles = 0
        self._update_info()

    def detach(self) -> None:
        if self.live is not None:
            self.live.detach()
            self.live = None

    def show_scene(self, items, technique, light, *, camera=None) -> None:
        """Draw ``items`` with a shadow technique.

        Parameters
        ----------
        items : list of (Mesh, material, SceneMesh)
        technique : a fresh shadow technique instance
        light : render.light.Light
        camera : scene.Camera or None
            Applied to the (shared) camera, e.g. for the first frame of a model.

        Raises whatever the technique raises when it cannot be installed (then the view is
        left without shadows, drawn with the plain technique ``NoShadows``).
        """
        self.detach()
        self.renderer.RemoveAllViewProps()
        keep = {}
        actors = []
        for mesh, material, _ in items:
            cached = self.actors.get(id(mesh))
            if cached is not None and cached[0] is mesh:
                actor = cached[1]
                reset_actor(actor, material)
            else:
                actor = make_actor(mesh, material)
            keep[id(mesh)] = (mesh, actor)
            actors.append(actor)
            self.renderer.AddActor(actor)
        self.actors = keep
        self.triangles = int(items[0][0].n_faces) if items else 0
        if camera is not None:
            camera.apply(self.renderer.GetActiveCamera())
        self.renderer.ResetCameraClippingRange()
        scene_meshes = [sm for _, _, sm in items]
        try:
            self.live = LiveShadows(self.renderer, self.window, actors, scene_meshes, light, technique)
        except Exception:
            for (mesh, material, _), actor in zip(items, actors):
                reset_actor(actor, material)
            self.live = LiveShadows(self.renderer, self.window, actors, scene_meshes, light, NoShadows())
            raise
        finally:
            self._update_info()

    def adopt(self, mesh, actor) -> None:
        """Use ``actor`` (already built for ``mesh``, e.g. on a loading thread) when
        ``mesh`` is next shown."""
        self.actors[id(mesh)] = (mesh, actor)

    def move_light(self, light) -> None:
        if self.live is not None:
            self.live.move_light(light)


class ViewRow(QWidget):
    """Up to three :class:`RenderView` side by side with one shared camera.

    Signals
    -------
    resized()
        The views changed shape (the row was resized or views were shown or hidden),
        announced once the layout has settled.
    """

    resized = Signal()

    def __init__(self, specs, parent: QWidget | None = None):
        super().__init__(parent)
        self.views = {key: RenderView(key, title) for key, title in specs}
        self.camera = _vtk.vtkCamera()
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        for view in self.views.values():
            view.renderer.SetActiveCamera(self.camera)
            view.rendered.connect(self._propagate)
            lay.addWidget(view, 1)
        self._last_camera = None
        self._syncing = False
        self._slow = QTimer(self)
        self._slow.setSingleShot(True)
        self._slow.setInterval(VIEWER.linked_redraw_ms)
        self._slow.timeout.connect(self._render_slow)
        self._pending_slow: set = set()
        self._shaped = QTimer(self)
        self._shaped.setSingleShot(True)
        self._shaped.setInterval(0)
        self._shaped.timeout.connect(self.resized)

    def set_count(self, n: int) -> None:
        """Show the first ``n`` views (1 to 3)."""
        for i, view in enumerate(self.views.values()):
            view.setVisible(i < n)
        self._shaped.start()

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self._shaped.start()

    def aspect(self) -> float:
        """Width over height of the narrowest view shown (1 before any has a size): the
        views share one camera, which must frame the model in each."""
        shapes = [v.canvas.width() / v.canvas.height() for v in self.views.values()
                  if v.isVisible() and v.canvas.width() > 0 and v.canvas.height() > 0]
        return min(shapes) if shapes else 1.0

    def camera_state(self) -> tuple:
        """The shared camera's position, focal point, view-up and view angle."""
        c = self.camera
        return (c.GetPosition(), c.GetFocalPoint(), c.GetViewUp(), c.GetViewAngle())

    def _propagate(self, source: RenderView) -> None:
        state = self.camera_state()
        if self._syncing or state == self._last_camera:
            return
        self._last_camera = state
        self._syncing = True
        try:
            for view in self.views.values():
                if view is source or not view.isVisible():
                    continue
                if view.triangles <= CHEAP_TRIANGLES:
                    view.renderer.ResetCameraClippingRange()
                    view.render()
                else:
                    self._pending_slow.add(view.key)
        finally:
            self._syncing = False
        if self._pending_slow:
            self._slow.start()

    def flush_pending(self) -> None:
        """Redraw the views still waiting for the camera to rest, now."""
        self._slow.stop()
        self._render_slow()

    def _render_slow(self) -> None:
        self._syncing = True
        try:
            for key in sorted(self._pending_slow):
                view = self.views[key]
                view.renderer.ResetCameraClippingRange()
                view.render()
        finally:
            self._pending_slow.clear()
            self._syncing = False

    def render_all(self, only=None) -> None:
        """Redraw every view (or those whose keys are in ``only``), LOD views first."""
        self._syncing = True
        try:
            for view in sorted(self.views.values(), key=lambda v: v.triangles > CHEAP_TRIANGLES):
                if only is not None and view.key not in only:
                    continue
                view.renderer.ResetCameraClippingRange()
                view.render()
        finally:
            self._last_camera = self.camera_state()
            self._syncing = False
