"""``meshlab-vis info PATH [--json]``: validate a mesh file and print its statistics."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from meshlab_vis.commands.inputs import MESH_HELP, add_input_options
from meshlab_vis.io.read import read_mesh
from meshlab_vis.mesh import mesh_stats


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("path", type=Path, help=MESH_HELP)
    parser.add_argument("--json", action="store_true", help="print JSON")
    add_input_options(parser)


def run(args) -> int:
    mesh, weld = read_mesh(args.path, weld=args.weld)
    stats = mesh_stats(mesh)
    if weld is not None:
        stats = {"vertices_in_file": weld.before, **stats}
    if args.json:
        print(json.dumps({"path": str(args.path), **stats}, indent=2))
        return 0
    print(f"{args.path}: valid triangle mesh")
    if weld is not None:
        print(f"  {weld.describe()}")
    width = max(len(k) for k in stats)
    for key, value in stats.items():
        if isinstance(value, float):
            value = f"{value:.6g}"
        elif isinstance(value, list):
            value = " ".join(f"{x:.6g}" for x in value)
        elif isinstance(value, int) and not isinstance(value, bool):
            value = f"{value:,}"
        print(f"  {key:<{width}}  {value}")
    warnings = []
    if stats["degenerate_faces"]:
        warnings.append(f"{stats['degenerate_faces']:,} degenerate (zero-area) faces")
    if stats["nonmanifold_edges"]:
        warnings.append(f"{stats['nonmanifold_edges']:,} non-manifold edges")
    if stats["unreferenced_vertices"]:
        warnings.append(f"{stats['unreferenced_vertices']:,} unreferenced vertices")
    for w in warnings:
        print(f"  warning: {w}")
    return 0
