"""The corpus: real and procedural meshes the tests and ``benchmarks/bench_corpus.py`` use.

``CORPUS`` maps a name to a :class:`CorpusEntry` (its loader, where it comes from, what
makes it hard). Three kinds:

- pymeshlab's sample meshes (shipped inside the installed package): scans and game-style
  models of 3k-56k faces;
- public test models committed under ``tests/data`` (source and licence in
  ``tests/data/README.md``);
- procedural hard cases (:mod:`data_gen.hard_cases`, and the layered cases of
  ``data_gen.layered`` where that module is installed).

``load(name)`` returns the mesh; ``names(small=True)`` the entries cheap enough for the
default test suite.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from data_gen import hard_cases
from meshlab_vis.errors import MeshError
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import Mesh, as_mesh

#: Where the committed public test models are.
DATA_DIR = Path(__file__).resolve().parent.parent / "tests" / "data"


@dataclass(frozen=True)
class CorpusEntry:
    """One corpus mesh: ``load()`` builds or reads it; ``source`` says where it comes from,
    ``hard`` what makes it hard; ``small`` marks entries under about 30k faces that load
    in well under a second (the default suite's)."""

    name: str
    load: Callable[[], Mesh]
    source: str
    hard: str
    small: bool = False


def _pymeshlab_sample(filename: str) -> Callable[[], Mesh]:
    def load() -> Mesh:
        import pymeshlab

        path = Path(pymeshlab.__file__).parent / "tests" / "sample_meshes" / filename
        if not path.exists():
            raise MeshError(f"pymeshlab's sample mesh {filename} is missing ({path}); reinstall pymeshlab")
        return load_mesh(path)

    return load


def _committed(filename: str) -> Callable[[], Mesh]:
    def load() -> Mesh:
        path = DATA_DIR / filename
        if not path.exists():
            raise MeshError(f"corpus model {filename} is missing from {DATA_DIR}; restore it from the repository")
        return load_mesh(path)

    return load


def _layered(function: str) -> Callable[[], Mesh]:
    def load() -> Mesh:
        module = importlib.import_module("data_gen.layered")
        made = getattr(module, function)()
        return made if isinstance(made, Mesh) else as_mesh(np.asarray(made[0]), np.asarray(made[1]))

    return load


def _has_layered() -> bool:
    try:
        importlib.import_module("data_gen.layered")
    except ImportError:
        return False
    return True


_ENTRIES = [
    CorpusEntry("bunny", _pymeshlab_sample("bunny.obj"), "pymeshlab sample (Stanford bunny scan)",
                "a scan: ears thin at the tips"),
    CorpusEntry("bone", _pymeshlab_sample("bone.ply"), "pymeshlab sample", "long and thin, coarse", small=True),
    CorpusEntry("airplane", _pymeshlab_sample("airplane.obj"), "pymeshlab sample",
                "thin wings and tail fins", small=True),
    CorpusEntry("cow", _pymeshlab_sample("cow.obj"), "pymeshlab sample", "legs, horns, ears", small=True),
    CorpusEntry("bunny10k_textured", _pymeshlab_sample("bunny10k_textured.obj"), "pymeshlab sample",
                "open (holes in the base), texture coordinates", small=True),
    CorpusEntry("colored_airplane", _pymeshlab_sample("colored_airplane.ply"), "pymeshlab sample",
                "per-vertex colours, thin wings", small=True),
    CorpusEntry("spot", _committed("spot.obj"), "Keenan Crane's Spot (CC0), tests/data",
                "a character: horns, legs, creased quads", small=True),
    CorpusEntry("fandisk", _committed("fandisk.obj"), "Hoppe's fandisk CAD part, tests/data",
                "sharp creases between smooth patches", small=True),
    CorpusEntry("quadruped", hard_cases.quadruped, "data_gen.hard_cases",
                "four thin legs, a thin tail, ears: QEC without topology drops them"),
    CorpusEntry("hand", hard_cases.hand, "data_gen.hard_cases", "five fingers a finger's width apart"),
    CorpusEntry("gear", hard_cases.gear, "data_gen.hard_cases",
                "a CAD part: 90-degree creases on every tooth and rim, genus 1", small=True),
    CorpusEntry("many_components", hard_cases.many_components, "data_gen.hard_cases",
                "40 separate shells of different sizes"),
    CorpusEntry("cow_z_up", lambda: hard_cases.z_up(_pymeshlab_sample("cow.obj")()), "data_gen.hard_cases",
                "the cow with +Z up", small=True),
]
_LAYERED = [
    ("eyeball_socket", "an eyeball inside its socket (a nested closed shell)"),
    ("mouth_interior", "a mouth interior behind the lips"),
    ("sheet_over_body", "a thin sheet lying just over a body"),
    ("nested_shells", "an analytic displaced sphere over an inner shell at 0.9 R, a thin sheet on top"),
]
if _has_layered():
    _ENTRIES += [CorpusEntry(name, _layered(name), "data_gen.layered", hard) for name, hard in _LAYERED]

#: Name -> entry, in a fixed order.
CORPUS: dict[str, CorpusEntry] = {entry.name: entry for entry in _ENTRIES}


def names(*, small: bool = False) -> list[str]:
    """The corpus' names (only the small ones with ``small``)."""
    return [name for name, entry in CORPUS.items() if entry.small or not small]


def load(name: str) -> Mesh:
    """The corpus mesh ``name``.

    Raises
    ------
    MeshError
        Unknown name (the message lists the known ones).
    """
    if name not in CORPUS:
        raise MeshError(f"no corpus mesh named {name!r}; known: {', '.join(CORPUS)}")
    return CORPUS[name].load()
