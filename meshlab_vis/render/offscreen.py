"""Off-screen renders: a material view (an image, a depth-derived mask and a frame time)
and the depth seen from a light."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass, replace

import numpy as np

from meshlab_vis.defaults import DEMO
from meshlab_vis.errors import MeshlabVisError, RenderError
from meshlab_vis.mesh import Mesh
from meshlab_vis.render.light import Light
from meshlab_vis.render.live_shadows import LiveShadows
from meshlab_vis.render.polydata import to_pyvista
from meshlab_vis.render.readback import read_buffer
from meshlab_vis.render.scene import make_lights
from meshlab_vis.render.shadow_scene import Camera
from meshlab_vis.render.shadows import ShadowTechnique

BACKGROUND = (1.0, 1.0, 1.0)


@dataclass(frozen=True, eq=False)
class View:
    """A rendered view: ``image`` (h, w, 3) uint8, ``mask`` (h, w) bool (model pixels),
    ``frame_time_s`` (median over timed frames) and ``frame_times_s`` (each frame);
    ``depth`` (h, w) float32 in [0, 1] (the depth buffer, 1 = background, top row first)
    and ``camera`` (the camera with the clipping range it was drawn with) when known."""

    image: np.ndarray
    mask: np.ndarray
    frame_time_s: float
    frame_times_s: tuple
    depth: np.ndarray | None = None
    camera: Camera | None = None

    def surface_points(self) -> np.ndarray:
        """The model point each pixel shows, (h, w, 3) float32 in world units, NaN where
        the pixel shows the background: each pixel's ray through its centre
        (:meth:`Camera.pixel_rays`) out to the eye-space depth its depth value stands for."""
        if self.depth is None or self.camera is None:
            raise RenderError("this view was rendered without its depth buffer and camera")
        h, w = self.depth.shape
        origin, dirs = self.camera.pixel_rays((w, h))
        near, far = self.camera.clipping_range
        ndc = 2.0 * self.depth.astype(np.float64) - 1.0
        # OpenGL's perspective depth: z_ndc = (f + n - 2 f n / z_eye) / (f - n), inverted.
        z_eye = 2.0 * far * near / np.maximum(far + near - ndc * (far - near), 1e-300)
        forward = self.camera.basis()[2]
        points = origin + dirs * (z_eye / (dirs @ forward))[..., None]
        points[~self.mask] = np.nan
        return points.astype(np.float32)


def time_frames(window, *, max_frames: int, budget_s: float = DEMO.frame_budget_s, on_frame=None) -> list[float]:
    """Time full re-renders of ``window``: at least one frame, then more until
    ``max_frames`` or until ``budget_s`` seconds are spent (a 3.6M-triangle view costs
    most of a second per frame, a 500-triangle view milliseconds). ``on_frame(times)`` is called
    after each frame (progress)."""
    times: list[float] = []
    spent = 0.0
    while len(times) < max(1, max_frames) and (not times or spent < budget_s):
        start = time.perf_counter()
        window.Render()
        window.WaitForCompletion()
        times.append(time.perf_counter() - start)
        spent += times[-1]
        if on_frame is not None:
            on_frame(times)
    return times


def _frame_progress(progress, first_s: float, max_frames: int, budget_s: float):
    """``on_frame`` for :func:`time_frames` that reports the view's progress, counting
    the first frame as done and each timed frame as costing what the first did at most
    (the expected frames: as many as ``max_frames`` and ``budget_s`` allow)."""
    expected = first_s * min(max(1, max_frames), max(1, int(np.ceil(budget_s / max(first_s, 1e-9))) + 1))
    total = first_s + expected

    def on_frame(times):
        progress.update(min(0.99, (first_s + sum(times)) / total), f"timed frame {len(times)}")

    progress.update(first_s / total, "timing frames")
    return on_frame


def render_view(actors, camera: Camera, light: Light, *, size: int = 1024,
                shadows: bool | ShadowTechnique = True, repeats: int = 3, budget_s: float = DEMO.frame_budget_s,
                mode: str = "lit", multi_samples: int = 4, progress=None, before_timing=None) -> View:
    """Render ``actors`` off-screen once, read colour and depth, then time re-renders.

    ``light``: the key light (:func:`~meshlab_vis.render.light.key_light`) and its fill.
    ``multi_samples``: MSAA samples per pixel (4 = PyVista's default; 0 = off, about
    twice as fast on llvmpipe for dense meshes, with aliasing).
    ``shadows``: False (none), True (VTK's shadow-map pass) or a
    :class:`~meshlab_vis.render.shadows.ShadowTechnique` such as ``ShadowMap()`` (owned
    by this view; it draws the key light as its
    :meth:`~meshlab_vis.render.light.Light.uniform_cone`), which also offers
    ``mode="mask"`` (red = light visibility, green = a surface).
    The first frame (shader compilation, uploads) is not timed; then between one and
    ``repeats`` frames are timed (see :func:`time_frames`); ``repeats=0`` times none.
    ``progress``: a :class:`~meshlab_vis.progress.Progress` whose running stage is told
    how far the frames are (a dense view's frames take seconds each).
    ``before_timing``: called after the first frame is read and before the timed frames
    (a view drawn beside other work waits there until the machine is quiet, so the work
    beside it does not slow the frames it times).
    """
    import pyvista as pv

    technique = shadows if isinstance(shadows, ShadowTechnique) else None
    if mode not in ("lit", "mask") or (mode == "mask" and technique is None):
        raise RenderError(f"render mode must be 'lit', or 'mask' with a shadow technique; got {mode!r}")
    pl = pv.Plotter(off_screen=True, window_size=(size, size), lighting="none")
    pl.ren_win.SetMultiSamples(int(multi_samples))  # MSAA samples per pixel (0 = off)
    try:
        pl.set_background((0.0, 0.0, 0.0) if mode == "mask" else BACKGROUND)
        for actor in actors:
            pl.renderer.AddActor(actor)
        if technique is not None:
            # The technique adds the key light as VTK light 0; the fill comes after.
            # (It hooks itself to the renderer's render events, which keep it alive.)
            LiveShadows(pl.renderer, pl.ren_win, list(actors), [], light.uniform_cone(), technique, mode=mode)
            for fill in make_lights(light, camera)[1:]:
                pl.renderer.AddLight(fill)
        else:
            for vl in make_lights(light, camera):
                pl.renderer.AddLight(vl)
        camera.apply(pl.camera)
        pl.renderer.ResetCameraClippingRange()
        drawn_with = replace(camera, clipping_range=tuple(pl.camera.GetClippingRange()))
        if shadows is True:
            pl.enable_shadows()
        window = pl.ren_win
        first = time.perf_counter()
        window.Render()
        image = read_buffer(window)
        depth = read_buffer(window, depth=True)
        mask = depth < 1.0
        first_s = time.perf_counter() - first
        if before_timing is not None and repeats > 0:
            before_timing()
        on_frame = None
        if progress is not None and repeats > 0:
            on_frame = _frame_progress(progress, first_s, repeats, budget_s)
        times = time_frames(window, max_frames=repeats, budget_s=budget_s, on_frame=on_frame) if repeats > 0 else []
    except MeshlabVisError:  # the render's own errors, a cancel from the progress
        raise
    except Exception as exc:  # VTK raises plain RuntimeErrors for context failures
        raise RenderError(f"off-screen rendering failed: {exc}") from None
    finally:
        if technique is not None and pl.renderer.GetPass() is not None:
            # The technique's passes hold GPU objects that closing the window alone leaks.
            pl.renderer.GetPass().ReleaseGraphicsResources(pl.ren_win)
        pl.close()
    if not mask.any():
        raise RenderError("the rendered view is empty: the model is outside the camera's view")
    ft = statistics.median(times) if times else float("nan")
    return View(image=image, mask=mask, frame_time_s=ft, frame_times_s=tuple(times), depth=depth, camera=drawn_with)


def light_depth_image(meshes: list[Mesh], light: Light, size: int = 256) -> np.ndarray:
    """Depth of ``meshes`` seen from the light's camera, (size, size) float in [0, 1]
    (0 = nearest surface, 1 = nothing), top row first.

    The view a shadow-map baker renders for a spot light: eye at the light, looking at
    its focal point, the cone's full angle as the field of view.
    """
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=(size, size), lighting="none")
    try:
        for mesh in meshes:
            pl.add_mesh(to_pyvista(mesh, attributes=False), color="white")
        cam = pl.camera
        cam.position = light.position
        cam.focal_point = light.focal_point
        d = np.subtract(light.focal_point, light.position)
        up = (0.0, 1.0, 0.0) if abs(d[1]) < 0.99 * np.linalg.norm(d) else (1.0, 0.0, 0.0)
        cam.up = up
        cam.view_angle = 2.0 * light.cone_angle
        pl.renderer.ResetCameraClippingRange()
        pl.ren_win.Render()
        depth = read_buffer(pl.ren_win, depth=True)
    finally:
        pl.close()
    covered = depth < 1.0
    out = np.ones_like(depth, dtype=np.float64)
    if covered.any():
        # Stretch the covered range so the relief is visible (raw depths crowd near 1).
        lo, hi = float(depth[covered].min()), float(depth[covered].max())
        out[covered] = (depth[covered] - lo) / max(hi - lo, 1e-12) * 0.9
    return out
