"""meshlab_vis: real-time surface detail and shadows, measured against references.

The library is a chain of stages over numpy arrays in small frozen dataclasses
(:mod:`meshlab_vis.pipeline.stages`):
read -> simplify -> hausdorff -> atlas -> tangents -> bake -> render -> compare -> report.

The names below are the public API. Besides the mesh type and its readers (imported with
the package), each is loaded from its module on first use, so ``import meshlab_vis`` stays
cheap (no VTK, no solvers) until a stage is called::

    import meshlab_vis as mv

    high = mv.load_mesh("model.ply")          # or mv.from_pyvista(polydata)
    lod = mv.build_lod(high, mv.Options(faces=500, res=1024, samples=4))
    mv.write_obj_bundle("lod.obj", lod.low, mv.encode_normals(lod.bake.normal_ts))
"""

from __future__ import annotations

import importlib

from meshlab_vis.errors import BakeError, MeshError, MeshlabVisError, OptionError, OutputError, RenderError
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import Material, Mesh, as_material, as_mesh

__version__ = "0.1.0"

#: Public name -> the module that defines it (imported when the name is first used).
_LAZY = {
    # the chain and its options
    "Options": "meshlab_vis.pipeline.options",
    "STAGES": "meshlab_vis.pipeline.stages",
    "run_stages": "meshlab_vis.pipeline.stages",
    "build_lod": "meshlab_vis.pipeline.stages",
    "LodResult": "meshlab_vis.pipeline.stages",
    "run_demo": "meshlab_vis.pipeline.demo",
    "StageCache": "meshlab_vis.pipeline.cache",
    # the stages as functions
    "simplify": "meshlab_vis.geometry.simplify",
    "hausdorff": "meshlab_vis.geometry.distance",
    "build_atlas": "meshlab_vis.geometry.atlas",
    "compute_tangents": "meshlab_vis.geometry.tangents",
    "bake_maps": "meshlab_vis.bake.maps",
    "default_cage": "meshlab_vis.bake.maps",
    "render_comparison": "meshlab_vis.pipeline.comparison",
    "compare": "meshlab_vis.pipeline.comparison",
    # rendering and PyVista interop
    "Light": "meshlab_vis.render.light",
    "to_pyvista": "meshlab_vis.render.polydata",
    "from_pyvista": "meshlab_vis.render.polydata",
    "make_actor": "meshlab_vis.render.scene",
    "framing": "meshlab_vis.render.scene",
    "PhongMaterial": "meshlab_vis.render.materials",
    "NormalMapMaterial": "meshlab_vis.render.materials",
    "texture_from_array": "meshlab_vis.render.materials",
    "render_view": "meshlab_vis.render.offscreen",
    # files
    "save_obj": "meshlab_vis.io.obj",
    "write_obj_bundle": "meshlab_vis.io.obj",
    "write_glb": "meshlab_vis.io.gltf",
    "save_npz": "meshlab_vis.io.npz",
    "save_map": "meshlab_vis.io.images",
    "encode_normals": "meshlab_vis.bake.images",
}

__all__ = ["Mesh", "as_mesh", "Material", "as_material", "load_mesh", "MeshlabVisError", "MeshError", "OptionError", "BakeError",
           "RenderError", "OutputError", "__version__", *_LAZY]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'meshlab_vis' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
