"""The one module that imports VTK rendering classes (as pyvista's ``_vtk``).

Importing this module also loads the OpenGL2 backend so that off-screen windows work.
Without an X display, VTK is told to open EGL windows directly (instead of trying X
first and printing a warning on every window).
"""

import os

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

from vtkmodules.vtkCommonCore import (  # noqa: F401
    vtkCommand,
    vtkFloatArray,
    vtkPoints,
    vtkObject,
    vtkOutputWindow,
)
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkDataObject, vtkImageData, vtkPolyData  # noqa: F401
from vtkmodules.vtkIOImage import vtkImageImport  # noqa: F401
from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter  # noqa: F401
from vtkmodules.vtkRenderingCore import (  # noqa: F401
    vtkActor,
    vtkCamera,
    vtkLight,
    vtkRenderer,
    vtkRenderWindow,
    vtkTexture,
)
from vtkmodules.vtkRenderingOpenGL2 import (  # noqa: F401
    vtkCameraPass,
    vtkOpenGLPolyDataMapper,
    vtkOpenGLRenderer,
    vtkOpenGLTexture,
    vtkRenderPassCollection,
    vtkSequencePass,
    vtkShadowMapBakerPass,
    vtkShadowMapPass,
    vtkOpaquePass,
    vtkTranslucentPass,
    vtkVolumetricPass,
    vtkOverlayPass,
    vtkLightsPass,
    vtkRenderStepsPass,
)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401,E402  (registers the OpenGL backend)
import vtkmodules.vtkInteractionStyle  # noqa: F401,E402
from vtkmodules.vtkInteractionStyle import vtkInteractorStyleTrackballCamera  # noqa: F401,E402
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: F401,E402
from vtkmodules.vtkCommonCore import vtkUnsignedCharArray  # noqa: F401,E402
from vtkmodules.vtkRenderingOpenGL2 import vtkOpenGLVertexBufferObject  # noqa: F401,E402
