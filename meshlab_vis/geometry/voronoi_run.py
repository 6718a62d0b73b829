"""MeshLab's Voronoi atlas filter, run as a script in a fresh interpreter.

MeshLab draws the filter's seed samples from a random generator that lives as long as
the process and is never reseeded (vcg's ``SurfaceSampling::SamplingRandomGenerator``
of the filter's private mesh type, which no other filter can reach), so a second call
in one process continues the sequence the first left and gets other regions. Run in a
process of its own, every call starts from the generator's initial state.
:func:`meshlab_vis.geometry.voronoi_atlas.voronoi_charts` runs this file with
``python voronoi_run.py IN OUT``: ``IN`` an ``.npz`` with ``V (n, 3)`` float,
``F (m, 3)`` int32 and ``regions`` (); ``OUT`` an ``.npz`` with MeshLab's ``V (n2, 3)``,
``F (m2, 3)`` and ``wedge (3 m2, 2)`` (the UV of every face corner, face by face), or
``error`` (the message of a failure). Only numpy and pymeshlab are imported: the file is run by path, outside the
package.
"""

from __future__ import annotations

import sys

import numpy as np


def run(source: str, target: str) -> None:
    """Read the mesh from ``source``, run the filter and write its result to ``target``."""
    import pymeshlab

    data = np.load(source)
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(data["V"], data["F"]))
    try:
        ms.generate_voronoi_atlas_parametrization(regionnum=int(data["regions"]), overlapflag=False)
    except pymeshlab.PyMeshLabException as exc:
        np.savez(target, error=f"MeshLab's Voronoi atlas failed: {exc}")
        return
    out = ms.mesh(ms.mesh_number() - 1)
    if not out.has_wedge_tex_coord():
        np.savez(target, error="MeshLab's Voronoi atlas returned no texture coordinates")
        return
    np.savez(target, V=out.vertex_matrix(), F=out.face_matrix(), wedge=out.wedge_tex_coord_matrix())


if __name__ == "__main__":
    run(sys.argv[1], sys.argv[2])
