"""The meshes the bake-rule and atlas benchmarks measure on, each with its 500-face LOD.

pymeshlab's sample meshes (found in the installed package), the analytic displaced
sphere and the layered hard cases of ``data_gen.layered``; every LOD is made by
``meshlab_vis.geometry.simplify`` as the pipeline makes it.
"""

from __future__ import annotations

from pathlib import Path

from data_gen import displaced_sphere, layered
from meshlab_vis.geometry.simplify import simplify
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import Mesh

#: pymeshlab's sample meshes used (file names in its tests/sample_meshes folder).
SAMPLE_FILES = ("bunny.obj", "bone.ply", "airplane.obj", "cow.obj", "bunny10k_textured.obj", "colored_airplane.ply")
LOD_FACES = 500


def sample_dir() -> Path:
    import pymeshlab

    return Path(pymeshlab.__file__).parent / "tests" / "sample_meshes"


def inputs(names: list[str] | None = None) -> dict[str, Mesh]:
    """Name -> high-res mesh, in a fixed order (only ``names`` if given)."""
    makers = {Path(f).stem: (lambda f=f: load_mesh(sample_dir() / f)) for f in SAMPLE_FILES}
    makers["displaced_sphere"] = lambda: displaced_sphere(subdivisions=6, amplitude=0.03, frequency=7.0)[0]
    for name in ("nested_shells", "eyeball_socket", "mouth_interior", "sheet_over_body"):
        makers[name] = getattr(layered, name)
    return {name: make() for name, make in makers.items() if names is None or name in names}


def lod(mesh: Mesh, faces: int = LOD_FACES) -> Mesh:
    """The pipeline's LOD of ``mesh`` (with vertex normals)."""
    return simplify(mesh, faces=faces).mesh
