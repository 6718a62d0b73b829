"""meshlab_vis: real-time surface detail and shadows, measured against references.

The library is a chain of pure stages over numpy arrays (see ``pipeline``):
load/validate -> simplify -> parametrize -> tangents -> bake -> render -> compare -> report.
"""

from meshlab_vis.errors import BakeError, MeshError, MeshlabVisError, OptionError, RenderError
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import Mesh, as_mesh

__version__ = "0.1.0"

__all__ = [
    "Mesh",
    "as_mesh",
    "load_mesh",
    "MeshlabVisError",
    "MeshError",
    "OptionError",
    "BakeError",
    "RenderError",
    "__version__",
]
