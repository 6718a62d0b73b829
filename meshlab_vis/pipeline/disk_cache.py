"""Results that outlive a process: the loaded model and the pipeline stages, on disk.

A restart with the same input and options then skips the file parsing and every
pipeline stage (simplify, atlas, bake: tens of seconds on the default model).

* A loaded mesh is kept as one ``.npy`` file per array and read back memory-mapped: the
  arrays were validated when the file was first read, and the operating system pages
  them in as the renderer copies them (the default model's 170 MB cost about 0.6 s to
  read from its ``.npz``, 2 s with the window being built at the same time).
* A stage's result is one pickle.

Entries live under ``<cache dir>/viewer`` (``MESHLAB_VIS_CACHE`` moves the cache dir),
named by a hash of their key. Every key includes the input file's resolved path, size and
modification time (see ``MainWindow``), the stage's options and the library version, so
an edited file, other options or a new version compute again. Entries are written to a
temporary name and renamed into place; an entry that cannot be read counts as missing
and is removed; per kind, the ``keep`` most recently used entries are kept.

The pickles are only ever read from this directory, which the viewer alone writes.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import shutil
import tempfile
from pathlib import Path

import numpy as np
import platformdirs

from meshlab_vis import __version__
from meshlab_vis.defaults import VIEWER
from meshlab_vis.mesh import Mesh

#: Bump when what an entry holds changes.
FORMAT = 1
_MESH_ARRAYS = ("V", "F", "N")


def cache_dir() -> Path:
    """The project's cache directory: ``$MESHLAB_VIS_CACHE`` or the user cache dir (the
    built-in model is cached there too)."""
    env = os.environ.get("MESHLAB_VIS_CACHE")
    if env:
        return Path(env)
    return Path(platformdirs.user_cache_dir("meshlab_vis"))


def default_directory() -> Path:
    return cache_dir() / "viewer"


class DiskCache:
    """Pickled stage results and memory-mapped meshes under ``directory``.

    Parameters
    ----------
    directory : Path
        Created when the first entry is written.
    keep : int
        Entries kept per kind (``"mesh"`` or a stage name), least recently used dropped
        first.
    """

    def __init__(self, directory: Path, keep: int = VIEWER.disk_cache_per_stage):
        self.directory = Path(directory)
        self.keep = int(keep)

    def _path(self, kind: str, key, suffix: str) -> Path:
        digest = hashlib.sha1(repr((FORMAT, __version__, kind, key)).encode()).hexdigest()[:24]
        return self.directory / f"{kind}-{digest}{suffix}"

    # -- stage results
    def has(self, stage: str, key) -> bool:
        return self._path(stage, key, ".pkl").is_file()

    def get(self, stage: str, key):
        """The stored result, or None."""
        path = self._path(stage, key, ".pkl")
        try:
            with open(path, "rb") as f:
                value = pickle.load(f)
        except FileNotFoundError:
            return None
        except Exception:  # truncated or from an incompatible version: compute it again
            _remove(path)
            return None
        _touch(path)
        return value

    def put(self, stage: str, key, value) -> None:
        """Store a result (failures to write are ignored: the cache is an optimisation)."""
        path = self._path(stage, key, ".pkl")
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=self.directory)
            try:
                with os.fdopen(fd, "wb") as f:
                    pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
                os.replace(tmp, path)
            finally:
                _remove(Path(tmp))
        except OSError:
            return
        self._prune(stage, ".pkl")

    # -- meshes
    def get_mesh(self, key) -> Mesh | None:
        """A stored mesh with memory-mapped, read-only arrays, or None."""
        folder = self._path("mesh", key, "")
        try:
            arrays = {name: np.asarray(np.load(folder / f"{name}.npy", mmap_mode="r", allow_pickle=False))
                      for name in _MESH_ARRAYS if (folder / f"{name}.npy").is_file()}
        except Exception:
            _remove(folder)
            return None
        if "V" not in arrays or "F" not in arrays:
            return None
        _touch(folder)
        return Mesh(**arrays)

    def put_mesh(self, key, mesh: Mesh) -> None:
        folder = self._path("mesh", key, "")
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=self.directory))
            try:
                for name in _MESH_ARRAYS:
                    value = getattr(mesh, name)
                    if value is not None:
                        np.save(tmp / f"{name}.npy", value, allow_pickle=False)
                _remove(folder)
                os.replace(tmp, folder)
            finally:
                _remove(tmp)
        except OSError:
            return
        self._prune("mesh", "")

    # -- housekeeping
    def _prune(self, kind: str, suffix: str) -> None:
        entries = []
        for p in self.directory.glob(f"{kind}-*{suffix}"):
            try:
                if suffix or p.is_dir():
                    entries.append((p.stat().st_mtime_ns, p))
            except OSError:  # removed meanwhile (another viewer pruning)
                pass
        entries.sort(reverse=True)
        for _, stale in entries[self.keep:]:
            _remove(stale)


def _touch(path: Path) -> None:
    try:
        os.utime(path)
    except OSError:
        pass


def _remove(path: Path) -> None:
    try:
        if path.is_dir():
            shutil.rmtree(path)
        else:
            path.unlink()
    except OSError:  # already gone, or not ours to remove: the entry is recomputed anyway
        pass
