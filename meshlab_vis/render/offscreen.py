"""Off-screen rendering of one view: an image, a depth-derived mask and a frame time."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

import numpy as np

from meshlab_vis.errors import RenderError
from meshlab_vis.render.live_shadows import LiveShadows, spot_light
from meshlab_vis.render.readback import read_buffer
from meshlab_vis.render.scene import Camera, KeyLight, make_lights

BACKGROUND = (1.0, 1.0, 1.0)


@dataclass(frozen=True, eq=False)
class View:
    """A rendered view: ``image`` (h, w, 3) uint8, ``mask`` (h, w) bool (model pixels),
    ``frame_time_s`` (median over timed frames) and ``frame_times_s`` (each frame)."""

    image: np.ndarray
    mask: np.ndarray
    frame_time_s: float
    frame_times_s: tuple


def time_frames(window, *, max_frames: int, budget_s: float = 1.0) -> list[float]:
    """Time full re-renders of ``window``: at least one frame, then more until
    ``max_frames`` or until ``budget_s`` seconds are spent (a 3.6M-triangle view costs
    seconds per frame, a 500-triangle view milliseconds)."""
    times: list[float] = []
    spent = 0.0
    while len(times) < max(1, max_frames) and (not times or spent < budget_s):
        start = time.perf_counter()
        window.Render()
        window.WaitForCompletion()
        times.append(time.perf_counter() - start)
        spent += times[-1]
    return times


def render_view(actors, camera: Camera, light: KeyLight, *, size: int = 1024, shadows=True,
                repeats: int = 3, budget_s: float = 1.0, mode: str = "lit", multi_samples: int = 4) -> View:
    """Render ``actors`` off-screen once, read colour and depth, then time re-renders.

    ``multi_samples``: MSAA samples per pixel (4 = PyVista's default; 0 = off, about
    twice as fast on llvmpipe for dense meshes, with aliasing).
    ``shadows``: False (none), True (VTK's shadow-map pass) or a technique of
    :mod:`meshlab_vis.render.shadows` such as ``ShadowMap()`` (owned by this view), which
    also offers ``mode="mask"`` (red = light visibility, green = a surface).
    The first frame (shader compilation, uploads) is not timed; then between one and
    ``repeats`` frames are timed (see :func:`time_frames`); ``repeats=0`` times none.
    """
    import pyvista as pv

    technique = shadows if hasattr(shadows, "install") else None
    if mode not in ("lit", "mask") or (mode == "mask" and technique is None):
        raise RenderError(f"render mode must be 'lit', or 'mask' with a shadow technique; got {mode!r}")
    pl = pv.Plotter(off_screen=True, window_size=(size, size), lighting="none")
    pl.ren_win.SetMultiSamples(int(multi_samples))  # MSAA samples per pixel (0 = off)
    try:
        pl.set_background((0.0, 0.0, 0.0) if mode == "mask" else BACKGROUND)
        for actor in actors:
            pl.renderer.AddActor(actor)
        if technique is not None:
            # The technique adds the key light as VTK light 0; the camera fill comes after.
            # (It hooks itself to the renderer's render events, which keep it alive.)
            LiveShadows(pl.renderer, pl.ren_win, list(actors), [], spot_light(light), technique, mode=mode)
            for vtk_light in make_lights(light)[1:]:
                pl.renderer.AddLight(vtk_light)
        else:
            for vtk_light in make_lights(light):
                pl.renderer.AddLight(vtk_light)
        camera.apply(pl.camera)
        pl.renderer.ResetCameraClippingRange()
        if shadows is True:
            pl.enable_shadows()
        window = pl.ren_win
        window.Render()
        image = read_buffer(window)
        mask = read_buffer(window, depth=True) < 1.0
        times = time_frames(window, max_frames=repeats, budget_s=budget_s) if repeats > 0 else []
    except RenderError:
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
    return View(image=image, mask=mask, frame_time_s=ft, frame_times_s=tuple(times))
