"""Stage results kept between runs of the chain, in memory and optionally on disk.

The runner (:func:`~meshlab_vis.pipeline.stages.run_stages`) asks the cache for each
stage under its key (the stage's name, its options and its inputs' keys), so that moving
one slider re-runs only the stages downstream of it. With a
:class:`~meshlab_vis.pipeline.disk_cache.DiskCache`, results also go to disk and come
back from it after a restart.
"""

from __future__ import annotations

from collections import OrderedDict

from meshlab_vis.defaults import VIEWER
from meshlab_vis.mesh import Mesh
from meshlab_vis.pipeline.options import Options
from meshlab_vis.pipeline.stages import LodResult, build_lod, needed, stage_keys
from meshlab_vis.progress import Progress


class StageCache:
    """Results of the last few runs of every stage.

    Parameters
    ----------
    keep : int
        Results kept in memory per stage (least recently used dropped first): bakes at
        2048 px hold a few hundred MB each.
    disk : DiskCache or None
        Where results are also written, and looked up when memory has none.

    Attributes
    ----------
    ran : list of str
        The stages the last run computed (the others came from a cache).
    loaded : list of str
        The stages the last run read from disk.
    """

    def __init__(self, keep: int = VIEWER.cache_per_stage, disk=None):
        self.keep = int(keep)
        self.disk = disk
        self._store: dict[str, OrderedDict] = {}
        self.ran: list[str] = []
        self.loaded: list[str] = []

    def clear(self) -> None:
        self._store.clear()

    def begin(self) -> None:
        """Start a run: ``ran`` and ``loaded`` count from here."""
        self.ran = []
        self.loaded = []

    def has(self, stage: str, key) -> bool:
        return key in self._store.get(stage, ()) or (self.disk is not None and self.disk.has(stage, key))

    def plan_keys(self, keys: dict) -> list[str]:
        """The stages of ``keys`` (name -> key) that neither memory nor disk holds."""
        return [stage for stage, key in keys.items() if not self.has(stage, key)]

    def get(self, stage: str, key, compute):
        """The result of ``stage`` under ``key``: from memory, from disk, or ``compute()``."""
        store = self._store.setdefault(stage, OrderedDict())
        if key in store:
            store.move_to_end(key)
            return store[key]
        value = self.disk.get(stage, key) if self.disk is not None else None
        if value is not None:
            self.loaded.append(stage)
        else:
            value = compute()
            self.ran.append(stage)
            if self.disk is not None:
                self.disk.put(stage, key, value)
        store[key] = value
        while len(store) > self.keep:
            store.popitem(last=False)
        return value

    def plan(self, mesh_key, options: Options, until: str = "bake") -> list[str]:
        """The stages a run up to ``until`` with these options would compute."""
        keys = stage_keys(mesh_key, options)
        return self.plan_keys({name: keys[name] for name in needed(until)})

    def run(self, high: Mesh, mesh_key, options: Options, progress: Progress | None = None) -> LodResult:
        """The LOD of ``high`` (identified by ``mesh_key``, e.g. its path and modification
        time) for ``options``, computing only the stages not cached."""
        return build_lod(high, options, cache=self, mesh_key=mesh_key, progress=progress)

