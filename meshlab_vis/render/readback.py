"""Reading a rendered frame back from OpenGL: the one readback of every view."""

from __future__ import annotations

import numpy as np

from meshlab_vis.errors import RenderError
from meshlab_vis.render import _vtk


def read_buffer(window, *, depth: bool = False, alpha: bool = False,
                region: tuple[int, int, int, int] | None = None, rerender: bool = False) -> np.ndarray:
    """A frame of ``window`` read back from OpenGL (the back buffer), top row first.

    Parameters
    ----------
    window : vtkRenderWindow
    depth : bool
        Read the depth buffer instead of the colours.
    alpha : bool
        Colours with alpha (RGBA) instead of RGB.
    region : (x0, y0, width, height) int, pixels, optional
        Read only this rectangle, its lower-left corner at pixel (x0, y0) of the window
        (one tile of a tiled window); default the whole window.
    rerender : bool
        Draw the frame again, without swapping buffers, before reading: after a swap the
        back buffer of an on-screen window is undefined. False reads the last rendered
        frame as it is (off-screen windows), without drawing again.

    Returns
    -------
    (h, w, 3) or (h, w, 4) uint8
        Colours; or with ``depth``, (h, w) float32 in [0, 1] (1 = background).

    Raises
    ------
    RenderError
        Nothing could be read (no OpenGL context, an empty region).
    """
    grab = _vtk.vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.ReadFrontBufferOff()
    grab.SetShouldRerender(bool(rerender))
    if region is not None:
        x0, y0, w, h = region
        ww, wh = window.GetSize()
        grab.SetViewport(x0 / ww, y0 / wh, (x0 + w) / ww, (y0 + h) / wh)
    if depth:
        grab.SetInputBufferTypeToZBuffer()
    elif alpha:
        grab.SetInputBufferTypeToRGBA()
    else:
        grab.SetInputBufferTypeToRGB()
    grab.Update()
    out = grab.GetOutput()
    w, h, _ = out.GetDimensions()
    scalars = out.GetPointData().GetScalars()
    if scalars is None or w * h == 0:
        raise RenderError("could not read the rendered image back from OpenGL")
    if region is not None and (w, h) != tuple(region[2:]):
        raise RenderError(f"read a {w} x {h} image of the {region[2]} x {region[3]} region {region}")
    arr = _vtk.vtk_to_numpy(scalars).reshape(h, w, -1)[::-1]
    return np.ascontiguousarray(arr[..., 0] if depth else arr[..., : 4 if alpha else 3])
