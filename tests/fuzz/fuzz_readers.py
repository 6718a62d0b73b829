"""Coverage-guided fuzzing (atheris / libFuzzer) of one mesh reader.

    python tests/fuzz/fuzz_readers.py READER [libFuzzer options] [CORPUS_DIR ...]

READER is one of obj, mtl, ply, stl, off, gltf, glb, npz. An empty (or absent) first
corpus folder is filled with the seeds of ``tests/fuzz/seeds.py``. A finding is any
exception other than :class:`~meshlab_vis.errors.MeshError`, any warning other than a
reader's :class:`~meshlab_vis.errors.MeshWarning` (numpy's included), a crash, and with
``-timeout=10 -rss_limit_mb=2048`` (as ``make fuzz`` and the tests pass) an input that
runs over 10 s or grows the process past 2 GB.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import atheris

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1]))  # the project's own package before any installed copy

with atheris.instrument_imports(include=["meshlab_vis", "plyfile"]):
    import numpy as np

    from meshlab_vis.errors import MeshError, MeshWarning
    from meshlab_vis.io.mtl import parse_mtl
    from meshlab_vis.io.obj_read import decode_text
    from meshlab_vis.io.read import parse_mesh

from seeds import READERS, write_seeds  # noqa: E402


def check(reader: str, data: bytes) -> None:
    """Read ``data`` as ``reader``'s format; raise on anything but a clean answer."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", MeshWarning)  # a reader's own notices are answers
        with np.errstate(all="raise", under="ignore"):
            try:
                if reader == "mtl":
                    parse_mtl(decode_text(data, "MTL"), None)
                else:
                    parse_mesh(data, "." + reader)
            except MeshError:
                pass


def main(argv: list[str]) -> None:
    if len(argv) < 2 or argv[1] not in READERS:
        sys.exit(f"usage: {argv[0]} READER [libFuzzer options] [CORPUS ...]; READER: {', '.join(READERS)}")
    reader = argv.pop(1)
    corpora = [a for a in argv[1:] if not a.startswith("-")]
    if corpora and (not Path(corpora[0]).exists() or not any(Path(corpora[0]).iterdir())):
        write_seeds(reader, Path(corpora[0]))
    atheris.Setup(argv, lambda data: check(reader, data))
    atheris.Fuzz()


if __name__ == "__main__":
    main(sys.argv)
