"""The LOD pipeline stage by stage, each stage's result cached under the options it
depends on, so that moving one slider re-runs only the stages downstream of it.

Stages and the options they depend on (the key of each includes its input's key):

=========  ==========================================
simplify   input mesh, faces
hausdorff  simplify
atlas      simplify, method, res, gutter
tangents   atlas
bake       atlas (hence res), tangents, samples
=========  ==========================================

The stage functions are the library's (those ``pipeline.build_lod`` chains); the result
is a :class:`~meshlab_vis.pipeline.LodResult` like ``build_lod``'s. With a
:class:`~meshlab_vis.viewer.disk_cache.DiskCache`, results also go to disk and come back
from it after a restart.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

from meshlab_vis.defaults import DEMO, VIEWER
from meshlab_vis.errors import OptionError
from meshlab_vis.mesh import Mesh
from meshlab_vis.pipeline import LodResult
from meshlab_vis.progress import Progress, silent

STAGES = ("simplify", "hausdorff", "atlas", "tangents", "bake")


@dataclass(frozen=True)
class LodOptions:
    """The pipeline panel's options."""

    faces: int = VIEWER.faces
    method: str = "auto"
    res: int = VIEWER.res
    samples: int = VIEWER.samples
    gutter: int = DEMO.gutter

    def validate(self, high: Mesh) -> None:
        from meshlab_vis.bake.maps import check_resolution
        from meshlab_vis.bake.raster import sample_offsets
        from meshlab_vis.geometry.parametrize import UNFOLD_METHODS

        check_resolution(self.res, self.samples)
        sample_offsets(self.samples)
        if self.method != "auto" and self.method not in UNFOLD_METHODS:
            raise OptionError(f"unknown parametrization {self.method!r}; use auto or one of {', '.join(UNFOLD_METHODS)}")
        if not 4 <= self.faces < high.n_faces:
            raise OptionError(f"target faces {self.faces:,}: use 4 to {high.n_faces - 1:,} for this "
                              f"{high.n_faces:,}-face mesh")
        if not 1 <= self.gutter <= self.res // 8:
            raise OptionError(f"gutter {self.gutter}: use 1 to {self.res // 8} texels at {self.res} px")


def stage_keys(mesh_key, o: LodOptions) -> dict[str, tuple]:
    """The cache key of every stage for these options."""
    simplify = (mesh_key, o.faces)
    atlas = (simplify, o.method, o.res, o.gutter)
    return {"simplify": simplify, "hausdorff": simplify, "atlas": atlas, "tangents": atlas,
            "bake": (atlas, o.samples)}


class StageCache:
    """Results of the last few runs of every stage, in memory and optionally on disk.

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
        The stages the last :meth:`run` computed (the others came from a cache).
    loaded : list of str
        The stages the last :meth:`run` read from disk.
    """

    def __init__(self, keep: int = VIEWER.cache_per_stage, disk=None):
        self.keep = int(keep)
        self.disk = disk
        self._store: dict[str, OrderedDict] = {s: OrderedDict() for s in STAGES}
        self.ran: list[str] = []
        self.loaded: list[str] = []

    def clear(self) -> None:
        for store in self._store.values():
            store.clear()

    def _get(self, stage: str, key, compute):
        store = self._store[stage]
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

    def plan(self, mesh_key, options: LodOptions) -> list[str]:
        """The stages a :meth:`run` with these options would compute (neither in memory
        nor on disk)."""
        keys = stage_keys(mesh_key, options)
        return [s for s in STAGES if keys[s] not in self._store[s]
                and not (self.disk is not None and self.disk.has(s, keys[s]))]

    def run(self, high: Mesh, mesh_key, options: LodOptions, progress: Progress | None = None) -> LodResult:
        """The LOD of ``high`` for ``options``, computing only the stages not cached.

        ``mesh_key`` identifies ``high`` (e.g. its path and modification time).
        """
        progress = progress or silent()
        if self.plan(mesh_key, options):
            options.validate(high)  # (results in a cache were made with valid options)
        keys = stage_keys(mesh_key, options)
        self.ran = []
        self.loaded = []

        # The stage modules are imported only to compute (results read from disk import
        # just the modules their types live in).
        def staged(name, message, fn):
            def compute():
                with progress.stage(name, message):
                    return fn()
            return compute

        def simplify():
            from meshlab_vis.geometry.simplify import simplify

            return simplify(high, faces=options.faces, progress=progress)

        def hausdorff():
            from meshlab_vis.geometry.distance import hausdorff

            return hausdorff(high, simplified.mesh)

        def atlas():
            from meshlab_vis.geometry.atlas import build_atlas

            return build_atlas(simplified.mesh, method=options.method, resolution=options.res,
                               gutter=options.gutter, progress=progress)

        def tangents():
            from meshlab_vis.geometry.tangents import compute_tangents

            return compute_tangents(chart.mesh)

        def bake():
            from meshlab_vis.bake.maps import bake_maps, default_cage

            return bake_maps(high, low, res=options.res, samples=options.samples,
                             cage=default_cage(dist.max, high.bbox_diagonal()), object_space=False,
                             progress=progress)

        simplified = self._get("simplify", keys["simplify"], staged(
            "simplify", f"{high.n_faces:,} -> {options.faces:,} faces", simplify))
        dist = self._get("hausdorff", keys["hausdorff"], staged("hausdorff", "", hausdorff))
        chart = self._get("atlas", keys["atlas"], staged(
            "atlas", f"{options.method}, {options.res} px, gutter {options.gutter}", atlas))
        low = self._get("tangents", keys["tangents"], staged("tangents", "", tangents))
        baked = self._get("bake", keys["bake"], staged(
            "bake", f"normal map {options.res}x{options.res}, {options.samples} samples/texel", bake))
        return LodResult(low=low, atlas=chart, bake=baked, hausdorff=dist, staged=simplified.staged,
                         intermediate_faces=simplified.intermediate_faces)
