"""Reading a rendered frame back from OpenGL."""

from __future__ import annotations

import numpy as np

from meshlab_vis.render import _vtk


def read_buffer(window, *, depth: bool = False) -> np.ndarray:
    """The last rendered frame without rendering again: RGB (h, w, 3) uint8 or the depth
    buffer (h, w) float32 in [0, 1] (1 = background), top row first."""
    grab = _vtk.vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.ReadFrontBufferOff()
    grab.ShouldRerenderOff()
    if depth:
        grab.SetInputBufferTypeToZBuffer()
    else:
        grab.SetInputBufferTypeToRGB()
    grab.Update()
    out = grab.GetOutput()
    w, h, _ = out.GetDimensions()
    arr = _vtk.vtk_to_numpy(out.GetPointData().GetScalars())
    arr = arr.reshape(h, w, -1)[::-1]
    return np.ascontiguousarray(arr[..., 0] if depth else arr[..., :3])
