"""Off-screen rendering of one view: an image, a depth-derived mask and a frame time."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

import numpy as np

from meshlab_vis.errors import RenderError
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


def render_view(actors, camera: Camera, light: KeyLight, *, size: int = 1024, shadows: bool = True,
                repeats: int = 3) -> View:
    """Render ``actors`` off-screen and time ``repeats`` further identical frames.

    The first frame (shader compilation, uploads) is not timed. Each timed frame is a
    full ``Render()`` of the window followed by ``WaitForCompletion``.
    """
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=(size, size), lighting="none")
    try:
        pl.set_background(BACKGROUND)
        for actor in actors:
            pl.renderer.AddActor(actor)
        for vtk_light in make_lights(light):
            pl.renderer.AddLight(vtk_light)
        camera.apply(pl.camera)
        pl.renderer.ResetCameraClippingRange()
        if shadows:
            pl.enable_shadows()
        pl.render()
        image = np.asarray(pl.screenshot(return_img=True))[..., :3].copy()
        depth = pl.get_image_depth(fill_value=np.nan)
        mask = np.isfinite(np.asarray(depth))
        times = []
        window = pl.ren_win
        for _ in range(max(0, repeats)):
            start = time.perf_counter()
            window.Render()
            window.WaitForCompletion()
            times.append(time.perf_counter() - start)
    except RenderError:
        raise
    except Exception as exc:  # VTK raises plain RuntimeErrors for context failures
        raise RenderError(f"off-screen rendering failed: {exc}") from None
    finally:
        pl.close()
    if not mask.any():
        raise RenderError("the rendered view is empty: the model is outside the camera's view")
    ft = statistics.median(times) if times else float("nan")
    return View(image=image, mask=mask, frame_time_s=ft, frame_times_s=tuple(times))
