"""What the commands and the viewer load: the user's mesh file, or the built-in model,
and the options every command that takes an input shares (``--weld``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from data_gen import default_model, default_model_path
from meshlab_vis.io.read import FORMATS_TEXT, WELD_BY_DEFAULT, load_mesh
from meshlab_vis.mesh import Mesh
from meshlab_vis.progress import Progress

#: The help text of a mesh-file argument.
MESH_HELP = f"{FORMATS_TEXT} mesh"


def add_input_options(parser: argparse.ArgumentParser) -> None:
    """``--weld`` / ``--no-weld``: merge vertices of exactly equal position."""
    formats = ", ".join(s.lstrip(".").upper() for s in WELD_BY_DEFAULT)
    parser.add_argument("--weld", action=argparse.BooleanOptionalAction, default=None,
                        help=f"merge vertices of exactly equal position, for triangle soups (default: on for "
                             f"{formats}, off for the others)")


def load_input(path: Path | None, progress: Progress, weld: bool | None = None) -> tuple[Mesh, Path]:
    """The mesh at ``path``, or the built-in default model (built and cached on first
    use) when ``path`` is None; returns the mesh and the file it came from."""
    if path is None:
        return default_model(progress)
    return load_mesh(path, weld=weld), Path(path)


def describe_input(path: Path | None) -> str:
    """The load stage's progress text."""
    if path is not None:
        return str(path)
    return "default model" + ("" if default_model_path().exists() else " (first run: building and caching it, ~15 s)")


class Inputs:
    """The commands' inputs as the viewer takes them
    (:class:`~meshlab_vis.viewer.controller.ModelSource`): files, and the built-in model;
    ``weld`` as :func:`load_input` takes it."""

    def __init__(self, weld: bool | None = None):
        self.weld = weld

    def load(self, path: Path | None, progress: Progress) -> tuple[Mesh, Path]:
        return load_input(path, progress, self.weld)

    def default_path(self) -> Path:
        """Where the built-in model is cached (it may not exist yet)."""
        return default_model_path()


INPUTS = Inputs()
