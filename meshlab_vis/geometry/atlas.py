"""Texture atlases for any triangle mesh: charts, unfolding, packing.

:func:`build_atlas` segments the mesh into compact disk-like charts (seams on creases,
borders smoothed, see :mod:`meshlab_vis.geometry.charts`), unfolds every chart
(:mod:`meshlab_vis.geometry.parametrize`), bisects any chart that is not a disk, folds,
overlaps itself or (method ``"auto"``) stretches more than ``ATLAS.max_chart_stretch``
(in rounds: all pending charts are unfolded and checked together, their LSCM maps from
:func:`~meshlab_vis.geometry.parametrize.lscm_charts`), and packs the charts at one texel
density with a gutter in texels (:mod:`meshlab_vis.geometry.packing`); a chart that fits
nowhere in the layout is bisected there and its parts packed with the chart's own
unfolding (stretch unchanged, one more seam). Where that packing ends below the
utilization ``ATLAS_DENSITY.target``, charts too small for their gutter are merged into
their neighbours (each union unfolded anew and checked like any chart, within a stretch
budget) and packed again with the packer's restarts (:func:`_pack_dense`). The result
is valid by construction: every face in a chart, every UV triangle counter-clockwise, no
two charts closer than the gutter.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from meshlab_vis.defaults import ATLAS, ATLAS_DENSITY, DEGENERATE_AREA_REL, MAX_TEXTURE_RES, MIN_TEXTURE_RES
from meshlab_vis.errors import MeshError, OptionError
from meshlab_vis.geometry import charts as charting
from meshlab_vis.geometry.normals import face_normals
from meshlab_vis.geometry.packing import Placement, boundary_edges, min_area_rotation, pack
from meshlab_vis.geometry.parametrize import (
    UNFOLD_METHODS,
    boundary_loop,
    harmonic,
    lscm_charts,
    slim_steps,
    solved_or_none,
    unfold,
)
from meshlab_vis.geometry.uv_metrics import chart_l2_stretch, loops_self_intersect, signed_uv_areas
from meshlab_vis.geometry.voronoi_atlas import voronoi_charts
from meshlab_vis.mesh import Mesh, face_areas
from meshlab_vis.progress import Progress, silent

#: Methods of :func:`build_atlas`: ``"auto"`` picks per chart (LSCM, refined by SLIM where
#: LSCM stretches too much) and splits charts until each is nearly isometric;
#: ``"pymeshlab-voronoi"`` takes MeshLab's Voronoi atlas charts and UVs; the others apply
#: one disk unfolding to every chart.
ATLAS_METHODS = ("auto", "pymeshlab-voronoi") + UNFOLD_METHODS


@dataclass(frozen=True, eq=False)
class Atlas:
    """A mesh with a packed per-corner UV atlas.

    Attributes
    ----------
    mesh : Mesh
        The input mesh (same positions, faces and face order) with ``UV (k, 2)`` in
        [0, 1] and ``FUV (m, 3)``.
    chart : (m,) int64
        Chart id of every face, 0..n_charts-1 (the packed pieces: a chart split while
        packing counts as its parts).
    n_charts : int
    resolution : int
        Texture resolution (texels per side) the layout was packed for.
    gutter : int
        Least number of empty texels between two charts at ``resolution``.
    method : str
        The method asked for.
    density : float
        Texels per model unit (the same on every chart).
    chart_method : tuple of str
        The unfolding each chart got.
    """

    mesh: Mesh
    chart: np.ndarray
    n_charts: int
    resolution: int
    gutter: int
    method: str
    density: float
    chart_method: tuple[str, ...]


@dataclass(frozen=True)
class _Chart:
    patch: charting.Patch
    uv: np.ndarray  # (k, 2) model units, area equal to the 3D area
    method: str
    stretch: float = 1.0  # its own L2 stretch (1 where not measured)

    @cached_property
    def area(self) -> float:
        """Its area in its layout (model units squared: its 3D area)."""
        return float(abs(signed_uv_areas(self.uv, self.patch.F).sum()))

    @cached_property
    def outline(self) -> float:
        """Length of its outline in its layout (model units)."""
        e = boundary_edges(self.patch.F)
        return float(np.linalg.norm(self.uv[e[:, 0]] - self.uv[e[:, 1]], axis=1).sum())


def check_atlas_options(method: str, resolution: int, gutter: int) -> None:
    """Raise :class:`OptionError` for an unknown method, a resolution outside the texture
    limits or a gutter outside 0..resolution / 8 texels."""
    if method not in ATLAS_METHODS:
        raise OptionError(f"unknown atlas method {method!r}; use one of {', '.join(ATLAS_METHODS)}")
    if not MIN_TEXTURE_RES <= resolution <= MAX_TEXTURE_RES:
        raise OptionError(
            f"resolution {resolution} is outside {MIN_TEXTURE_RES}..{MAX_TEXTURE_RES} texels"
        )
    if not 0 <= gutter <= resolution // 8:
        raise OptionError(f"gutter {gutter} must be between 0 and {resolution // 8} texels at {resolution}")


def degenerate_faces(mesh: Mesh) -> np.ndarray:
    """Faces with (near) zero area or a repeated vertex, (d,) int64."""
    F = mesh.F
    repeated = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    tiny = face_areas(mesh.V, F) <= DEGENERATE_AREA_REL * max(mesh.bbox_diagonal(), 1e-300) ** 2
    return np.flatnonzero(repeated | tiny)


def _single_triangle(V: np.ndarray) -> np.ndarray:
    """Isometric layout of one triangle, (3, 2), counter-clockwise."""
    a = np.linalg.norm(V[1] - V[0])
    e1, e2 = V[1] - V[0], V[2] - V[0]
    x = e1 @ e2 / a
    y = np.linalg.norm(np.cross(e1, e2)) / a
    return np.array([[0.0, 0.0], [a, 0.0], [x, y]])


def _check(patches: list[charting.Patch], loops: list[np.ndarray], uv: np.ndarray,
           stretch: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Check layouts of several patches at once (``uv`` their vertices' UVs stacked in
    patch order): whether each is valid (finite, every triangle counter-clockwise, the
    outline a simple polygon), the layouts scaled so each chart's area equals its 3D area
    (uniform texel density), and each chart's L2 stretch (ones unless ``stretch``).

    Returns ``valid (k,) bool, scaled (n, 2), l2 (k,)``.
    """
    k = len(patches)
    nv = np.array([p.V.shape[0] for p in patches])
    nf = np.array([p.F.shape[0] for p in patches])
    v0, f0 = np.cumsum(nv) - nv, np.cumsum(nf) - nf
    V = np.concatenate([p.V for p in patches])
    F = np.concatenate([p.F + o for p, o in zip(patches, v0)])
    face_chart = np.repeat(np.arange(k), nf)
    finite = np.isfinite(uv).all(axis=1)
    uv = np.where(finite[:, None], uv, 0.0)
    a2 = signed_uv_areas(uv, F)
    mean = np.add.reduceat(np.abs(a2), f0) / nf
    nb = np.array([loop.size for loop in loops])
    crossed = loops_self_intersect(uv, np.concatenate([loop + o for loop, o in zip(loops, v0)]),
                                   np.concatenate([[0], np.cumsum(nb)]))
    valid = (np.logical_and.reduceat(finite, v0) & ~crossed
             & ~np.logical_or.reduceat(a2 <= ATLAS.fold_area_rel * mean[face_chart], f0))
    a3 = face_areas(V, F)
    sa2, sa3 = np.add.reduceat(a2, f0), np.add.reduceat(a3, f0)
    scale = np.ones(k)
    ok = (sa2 > 0) & (sa3 > 0)
    scale[ok] = np.sqrt(sa3[ok] / sa2[ok])
    scaled = uv * np.repeat(scale, nv)[:, None]
    l2 = np.ones(k)
    if stretch and valid.any():
        l2 = np.full(k, np.inf)
        l2[valid] = chart_l2_stretch(V, F, scaled, F, face_chart, k, areas=a3)[valid]
    return valid, scaled, l2


def _preset_chart(patch: charting.Patch, corner_uv: np.ndarray) -> _Chart | None:
    """A chart from given per-corner UVs ((mc, 3, 2), the patch's face order), if they are
    one consistent, valid layout of the patch."""
    uv = np.zeros((patch.V.shape[0], 2))
    uv[patch.F.ravel()] = corner_uv.reshape(-1, 2)
    if not np.allclose(uv[patch.F], corner_uv, rtol=0.0, atol=1e-9):
        return None  # the patch glues corners that the layout keeps apart
    loop = patch.F[0].copy() if patch.F.shape[0] == 1 else boundary_loop(patch.F)
    valid, scaled, _ = _check([patch], [loop], uv, stretch=False)
    return _Chart(patch, scaled, "pymeshlab-voronoi") if valid[0] else None


def _unfold_charts(patches: list[charting.Patch], method: str,
                   bound: float = ATLAS.max_chart_stretch) -> list[_Chart | None]:
    """Unfold disk patches; None for those where no candidate is valid (or, for "auto",
    where all stretch too much).

    ``"auto"`` (and charts of ``"pymeshlab-voronoi"`` that need a new unfolding) take LSCM
    where it is valid and, for ``"auto"``, stretches at most ``bound``;
    otherwise SLIM refines the LSCM map (or a uniform harmonic map where LSCM folds),
    unless LSCM stretched more than ``ATLAS.slim_max_start``: SLIM seldom brings such a
    chart under the bound, and splitting it is cheaper. The LSCM maps of all patches come
    from :func:`lscm_charts` and are checked together, as are each SLIM iteration's.
    """
    out: list[_Chart | None] = [None] * len(patches)
    multi = []
    for i, patch in enumerate(patches):
        if patch.F.shape[0] == 1:
            uv = np.zeros((patch.V.shape[0], 2))
            uv[patch.F[0]] = _single_triangle(patch.V[patch.F[0]])
            out[i] = _Chart(patch, uv, "isometric")
        else:
            multi.append(i)
    if not multi:
        return out
    auto = method == "auto"
    group = [patches[i] for i in multi]
    loops = [boundary_loop(p.F) for p in group]

    def accept(found: list[tuple[int, charting.Patch, np.ndarray, np.ndarray | None]], name: str) -> np.ndarray:
        """Check the layouts ``(out index, patch, loop, uv or None)`` together and keep
        the valid ones that stretch at most ``bound``; the L2 stretch
        of each (inf where invalid or None)."""
        fit = np.full(len(found), np.inf)
        have = [k for k, f in enumerate(found) if f[3] is not None]
        if not have:
            return fit
        valid, scaled, l2 = _check([found[k][1] for k in have], [found[k][2] for k in have],
                                   np.concatenate([found[k][3] for k in have]), auto)
        parts = np.split(scaled, np.cumsum([found[k][3].shape[0] for k in have])[:-1])
        for k, ok, part, stretch in zip(have, valid, parts, l2):
            if ok:
                fit[k] = stretch
                if stretch <= bound:
                    out[found[k][0]] = _Chart(found[k][1], part, name, float(stretch))
        return fit

    if not auto and method != "pymeshlab-voronoi":
        accept([(i, patch, loop, solved_or_none(lambda: unfold(patch.V, patch.F, method)))
                for i, patch, loop in zip(multi, group, loops)], method)
        return out
    starts = lscm_charts([(p.V, p.F, loop) for p, loop in zip(group, loops)])
    fit = accept([(i, patch, loop, start) for i, patch, loop, start in zip(multi, group, loops, starts)], "lscm")
    refined = []
    for j, (i, patch, loop) in enumerate(zip(multi, group, loops)):
        if out[i] is not None or ATLAS.slim_max_start < fit[j] < np.inf:
            continue  # LSCM fits, or is valid but too far off for SLIM to be worth it
        start = starts[j]
        if start is None or (signed_uv_areas(start, patch.F) <= 0).any():
            start = solved_or_none(lambda: harmonic(patch.V, patch.F, weights="uniform"))
        steps = None if start is None else solved_or_none(lambda: slim_steps(patch.V, patch.F, start))
        if steps is not None:
            refined.append((i, patch, loop, steps, np.inf))
    # SLIM one iteration at a time: a chart leaves when it is good enough, or when it
    # still stretches more than ATLAS.slim_give_up or would not reach the bound in the
    # iterations left at its last iteration's rate (later iterations lower the stretch
    # far less than the first: splitting such a chart is cheaper).
    for iteration in range(ATLAS.slim_iterations):
        if not refined:
            break
        fit = accept([(i, patch, loop, solved_or_none(lambda: next(steps))) for i, patch, loop, steps, _ in refined], "slim")
        left = ATLAS.slim_iterations - 1 - iteration
        refined = [(*r[:4], stretch) for r, stretch in zip(refined, fit)
                   if out[r[0]] is None and _slim_hopeful(r[4], stretch, left, bound)]
    return out


def _slim_hopeful(before: float, after: float, left: int, bound: float) -> bool:
    """Whether a chart whose SLIM stretch went from ``before`` to ``after`` in its last
    iteration (``before`` inf after the first) is worth ``left`` more iterations to
    reach ``bound``."""
    if left <= 0 or after > max(ATLAS.slim_give_up, bound):
        return False
    return not np.isfinite(before) or after - left * max(before - after, 0.0) <= bound


def _initial_charts(mesh: Mesh, usable: np.ndarray) -> int:
    """Number of seeds before splitting, from how much the normals disagree.

    The area-weighted mean of the unit normals has length 1 on a flat patch and 0 on a
    closed surface; ``ATLAS.initial_charts`` seeds go with the latter.
    """
    n = face_normals(mesh.V, mesh.F)[usable]
    w = face_areas(mesh.V, mesh.F)[usable]
    mean = (w[:, None] * n).sum(axis=0) / max(w.sum(), 1e-300)
    spread = 1.0 - float(np.linalg.norm(mean))
    return max(1, int(round(ATLAS.initial_charts * spread)))


def build_atlas(mesh: Mesh, *, method: str = "auto", resolution: int = ATLAS.resolution,
                gutter: int = ATLAS.gutter, progress: Progress | None = None) -> Atlas:
    """Cut a mesh into charts, unfold them and pack them into the unit square.

    Parameters
    ----------
    mesh : Mesh
        Any triangle mesh: closed or open, any genus, several components, non-manifold
        edges and vertices (cut into separate charts), zero-area faces (collapsed onto a
        corner of a neighbouring chart).
    method : str
        ``"auto"`` (LSCM, else SLIM, splitting charts until their L2 stretch is at most
        ``ATLAS.max_chart_stretch``) or one unfolding of ``UNFOLD_METHODS`` for every
        chart (charts are then split only when they fold or overlap).
    resolution : int
        Texture resolution the layout is packed for (texels per side).
    gutter : int
        Least number of empty texels between any two charts (and twice the margin to the
        atlas border) at ``resolution``.
    progress : Progress, optional

    Returns
    -------
    Atlas

    Raises
    ------
    OptionError
        Unknown method, resolution or gutter out of range.
    MeshError
        Zero-area faces that touch no other face (they cannot be placed in any chart).
    """
    check_atlas_options(method, resolution, gutter)
    progress = progress or silent()
    bad, usable = _usable_faces(mesh)
    graph = charting.face_graph(mesh.V, mesh.F, usable, crease_weight=ATLAS.crease_weight)
    neighbour = charting.neighbours(graph)
    progress.update(0.05, "segmenting")
    seed_chart, corner_uv = _seed_charts(mesh, method, graph, neighbour, usable)
    done = _unfolded_charts(mesh, graph, neighbour, seed_chart, corner_uv, method, float(usable.sum()),
                            progress)
    progress.update(0.8, "packing")
    done, placement = _pack_dense(mesh, graph, neighbour, done, method, resolution, gutter, progress)
    UV, FUV, chart = _assemble(mesh.F, done, placement, resolution, bad)
    n_charts = len(placement.pieces)
    progress.update(1.0, f"{n_charts} charts")
    out = mesh.replace(UV=np.clip(UV, 0.0, 1.0), FUV=FUV)
    return Atlas(out, chart, n_charts, resolution, gutter, method, placement.density,
                 tuple(done[p.chart].method for p in placement.pieces))


def _usable_faces(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """The degenerate faces (:func:`degenerate_faces`), (d,) int64, and which faces are
    not, (m,) bool.

    Raises
    ------
    MeshError
        Every face is degenerate.
    """
    m = mesh.F.shape[0]
    bad = degenerate_faces(mesh)
    usable = np.ones(m, bool)
    usable[bad] = False
    if not usable.any():
        raise MeshError(
            f"all {m} faces have zero area (first: {bad[:10].tolist()}); nothing can be "
            "parametrized"
        )
    return bad, usable


def _seed_charts(mesh: Mesh, method: str, graph: charting.FaceGraph, neighbour: np.ndarray,
                 usable: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Charting: the first chart of every face, (m,) int64 (-1 for unusable faces), and
    for ``"pymeshlab-voronoi"`` MeshLab's UV of every face corner, (m, 3, 2) (else None).

    MeshLab's Voronoi charts, or a segmentation (:func:`charting.segment`) seeded by how
    much the normals disagree (:func:`_initial_charts`).
    """
    if method == "pymeshlab-voronoi":
        seed_chart, corner_uv = voronoi_charts(mesh.V, mesh.F, graph, ATLAS.voronoi_regions)
        seed_chart[~usable] = -1
        return seed_chart, corner_uv
    seed_chart = charting.segment(graph, usable, _initial_charts(mesh, usable),
                                  iterations=ATLAS.lloyd_iterations, smoothing=ATLAS.smoothing,
                                  neighbour=neighbour)
    return seed_chart, None


def _unfolded_charts(mesh: Mesh, graph: charting.FaceGraph, neighbour: np.ndarray, seed_chart: np.ndarray,
                     corner_uv: np.ndarray | None, method: str, total: float, progress: Progress) -> list[_Chart]:
    """Unfolding and checking, in rounds: every pending chart is cut out and unfolded
    (together, :func:`_unfold_round`); the ones that fail the checks are bisected for
    the next round, until every face is in a chart that passed (``total`` usable faces
    for the progress).

    Raises
    ------
    MeshError
        A single face that cannot be unfolded, or more than ``ATLAS.max_splits`` splits.
    """
    order = np.argsort(seed_chart, kind="stable")
    bounds = np.flatnonzero(np.diff(seed_chart[order])) + 1
    # Queue entries: (faces, whether to try the preset corner UVs first).
    queue = [(p, corner_uv is not None) for p in np.split(order, bounds) if seed_chart[p[0]] >= 0]
    done: list[_Chart] = []
    splits = 0
    while queue:
        pending, queue = queue, []
        pieces, charts = _unfold_round(mesh, graph, pending, corner_uv, method)
        for piece, chart in zip(pieces, charts):
            faces = piece.faces
            if chart is None:
                if faces.size == 1 or splits >= ATLAS.max_splits:
                    raise MeshError(f"face {int(faces[0])} cannot be unfolded (is it degenerate?)")
                queue.extend((part, False) for part in charting.bisect(
                    graph, faces, smoothing=ATLAS.smoothing, neighbour=neighbour))
                splits += 1
                continue
            done.append(chart)
        progress.update(0.05 + 0.75 * sum(c.patch.faces.size for c in done) / total,
                        f"{len(done)} charts")
    return done


def _unfold_round(mesh: Mesh, graph: charting.FaceGraph, pending: list[tuple[np.ndarray, bool]],
                  corner_uv: np.ndarray | None, method: str,
                  bound: float = ATLAS.max_chart_stretch) -> tuple[list[charting.Patch], list[_Chart | None]]:
    """One round of unfolding: each pending chart ``(faces, try the preset UVs)`` cut
    out as a patch, and its checked layout (the preset corner UVs where asked for and
    valid, else :func:`_unfold_charts` of all disks together), None where it failed."""
    pieces, charts = [], []
    for faces, preset in pending:
        faces = np.sort(faces)
        piece = charting.patch(mesh.V, mesh.F, graph, faces)
        pieces.append(piece)
        charts.append(_preset_chart(piece, corner_uv[faces]) if piece.is_disk and preset else None)
    todo = [k for k, piece in enumerate(pieces) if charts[k] is None and piece.is_disk]
    for k, chart in zip(todo, _unfold_charts([pieces[k] for k in todo], method, bound)):
        charts[k] = chart
    return pieces, charts


def _chart_overhead(done: list[_Chart], resolution: int, gutter: int) -> np.ndarray:
    """Texels each chart's outline and gutter take per texel of its area, (c,) float, at
    the density where the packer's search starts (utilization ``ATLAS.pack_enough``): half
    a texel along the outline (the texels it crosses) and half the gutter beyond it."""
    area = np.array([c.area for c in done])
    perimeter = np.array([c.outline for c in done])
    return (0.5 + (gutter + 1) // 2) * perimeter / np.maximum(area * _start_density(done, resolution), 1e-300)


def _start_density(done: list[_Chart], resolution: int) -> float:
    """Texels per model unit at utilization ``ATLAS.pack_enough`` (where the packer's
    search starts)."""
    total = sum(c.area for c in done)
    return resolution * float(np.sqrt(ATLAS.pack_enough / max(total, 1e-300)))


def _footprint(chart: _Chart, density: float, pad: int) -> float:
    """Texels of a chart's minimum-area bounding rectangle at ``density``, grown by
    ``pad`` texels on every side."""
    p = chart.uv @ min_area_rotation(chart.uv).T * density
    w, h = np.ptp(p, axis=0)
    return (w + 2 * pad) * (h + 2 * pad)


def _merge_small_charts(mesh: Mesh, graph: charting.FaceGraph, done: list[_Chart], method: str,
                        resolution: int, gutter: int, progress: Progress) -> list[_Chart]:
    """Merge charts too small for their gutter into neighbours, in rounds.

    A chart whose outline and gutter take more than ``ATLAS_DENSITY.merge_overhead`` texels per
    texel of its own (:func:`_chart_overhead`) is paired with the neighbour it shares the
    most outline with (each chart in one pair per round, the pairs that remove the
    largest share of an outline first); every pair is unfolded anew as one chart
    (:func:`_unfold_round`, all pairs together) and kept where the union passes the
    checks of any chart (a disk, no fold or overlap; for ``"auto"`` its own stretch at
    most ``ATLAS_DENSITY.merge_stretch`` while the atlas's area-weighted L2 stays within
    ``ATLAS_DENSITY.merge_l2``) and its minimum-area rectangle, grown by half the gutter,
    is at most ``ATLAS_DENSITY.merge_footprint`` times the two charts' (a union that
    packs worse than its parts is no gain). Each kept merge takes a gutter's width along
    the shared outline off the atlas; up to ``ATLAS_DENSITY.merge_rounds`` rounds, until
    no pair is kept.
    """
    tried: set[tuple[int, int, int, int]] = set()
    for _ in range(ATLAS_DENSITY.merge_rounds):
        if len(done) < 2:
            break
        area = np.array([c.area for c in done])
        stretch = np.array([c.stretch for c in done])
        # Area-weighted squared stretch the merges may add: the atlas's L2 stays at most
        # ATLAS_DENSITY.merge_l2 (or where it is, if above).
        spent, budget = 0.0, max(area.sum() * ATLAS_DENSITY.merge_l2**2 - (area * stretch**2).sum(), 0.0)
        small = _chart_overhead(done, resolution, gutter) > ATLAS_DENSITY.merge_overhead
        if not small.any():
            break
        label = np.full(mesh.F.shape[0], -1, dtype=np.int64)
        for c, chart in enumerate(done):
            label[chart.patch.faces] = c
        pairs, shared = charting.chart_contacts(mesh.V, mesh.F, graph, label)
        ident = [(int(c.patch.faces[0]), c.patch.faces.size) for c in done]
        keep = (small[pairs[:, 0]] | small[pairs[:, 1]]) & np.array(
            [ident[a] + ident[b] not in tried for a, b in pairs], dtype=bool).reshape(-1)
        pairs, shared = pairs[keep], shared[keep]
        if not pairs.size:
            break
        outline = np.array([c.outline for c in done])
        share = shared / np.minimum(outline[pairs[:, 0]], outline[pairs[:, 1]])
        busy = np.zeros(len(done), bool)
        chosen = []
        for a, b in pairs[np.argsort(-share, kind="stable")]:
            if not (busy[a] or busy[b]):
                busy[a] = busy[b] = True
                chosen.append((a, b))
        tried.update(ident[a] + ident[b] for a, b in chosen)
        _, merged = _unfold_round(mesh, graph, [(np.concatenate([done[a].patch.faces, done[b].patch.faces]), False)
                                                for a, b in chosen], None, method, ATLAS_DENSITY.merge_stretch)
        gone = np.zeros(len(done), bool)
        fresh = []
        density, pad = _start_density(done, resolution), (gutter + 1) // 2
        for (a, b), chart in zip(chosen, merged):
            if chart is None or (_footprint(chart, density, pad) > ATLAS_DENSITY.merge_footprint
                                 * (_footprint(done[a], density, pad) + _footprint(done[b], density, pad))):
                continue
            more = area[[a, b]].sum() * chart.stretch**2 - (area[[a, b]] * stretch[[a, b]] ** 2).sum()
            if spent + more > budget:
                continue
            spent += more
            gone[a] = gone[b] = True
            fresh.append(chart)
        if not fresh:
            break
        done = [c for c, g in zip(done, gone) if not g] + fresh
        progress.update(0.8, f"{len(done)} charts after merging")
    return done


def _pack_dense(mesh: Mesh, graph: charting.FaceGraph, neighbour: np.ndarray, done: list[_Chart], method: str,
                resolution: int, gutter: int, progress: Progress) -> tuple[list[_Chart], Placement]:
    """Packing to the target utilization: the charts as they are (:func:`_pack_charts`
    without the tries past the search); where that ends below ``ATLAS_DENSITY.target``,
    the small charts merged (:func:`_merge_small_charts`) and packed again with those
    tries, the denser of the two kept. An atlas that reaches the target at once costs
    nothing more. MeshLab's charts (``"pymeshlab-voronoi"``) stay as they are: one
    packing with those tries. Returns the charts packed and their placement."""
    if method == "pymeshlab-voronoi":
        return done, _pack_charts(done, graph, neighbour, resolution, gutter)
    placement = _pack_charts(done, graph, neighbour, resolution, gutter, search_on=False)
    total = sum(c.area for c in done)
    if placement.density**2 * total >= ATLAS_DENSITY.target * resolution**2:
        return done, placement
    merged = _merge_small_charts(mesh, graph, done, method, resolution, gutter, progress)
    again = _pack_charts(merged, graph, neighbour, resolution, gutter)
    if again.density**2 * sum(c.area for c in merged) >= placement.density**2 * total:
        return merged, again
    return done, placement


def _pack_charts(done: list[_Chart], graph: charting.FaceGraph, neighbour: np.ndarray, resolution: int,
                 gutter: int, search_on: bool = True) -> Placement:
    """Packing: the charts at one texel density (:func:`pack`); a chart that fits
    nowhere is bisected there and its parts keep its unfolding."""

    def split(c: int, faces: np.ndarray) -> list[np.ndarray]:
        own = done[c].patch.faces  # sorted global ids; ``faces`` index them
        parts = charting.bisect(graph, own[faces], smoothing=ATLAS.smoothing, neighbour=neighbour)
        return [np.searchsorted(own, part) for part in parts]

    return pack([(c.uv, c.patch.F) for c in done], resolution=resolution, gutter=gutter,
                rotations=ATLAS.pack_rotations, precision=ATLAS.pack_precision,
                cell=max(1, -(-resolution // ATLAS.pack_grid)), split=split,
                max_splits=ATLAS.pack_splits, enough=ATLAS.pack_enough, search_on=search_on)


def _assemble(F: np.ndarray, done: list[_Chart], placement: Placement, resolution: int,
              bad: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Assembly: the packed pieces' UVs in texture units (not yet clipped to [0, 1]),
    (k, 2), their corners ``FUV`` (m, 3) and the piece of every face, (m,) int64, the
    degenerate faces ``bad`` collapsed onto a neighbouring chart."""
    m = F.shape[0]
    uv_parts, chart = [], np.full(m, -1, dtype=np.int64)
    FUV = np.full((m, 3), -1, dtype=np.int64)
    start = 0
    for c, piece in enumerate(placement.pieces):
        part = done[piece.chart]
        tris = part.patch.F[piece.faces]
        used, local = np.unique(tris, return_inverse=True)
        texel = placement.density * part.uv[used] @ piece.rotation.T + piece.offset
        uv_parts.append(texel / resolution)
        faces = part.patch.faces[piece.faces]
        FUV[faces] = local.reshape(tris.shape) + start
        chart[faces] = c
        start += used.size
    UV = np.concatenate(uv_parts)
    if bad.size:
        _attach_degenerate(F, bad, chart, FUV)
    return UV, FUV, chart


def _attach_degenerate(F: np.ndarray, bad: np.ndarray, chart: np.ndarray, FUV: np.ndarray) -> None:
    """Collapse every zero-area face onto the UV of one of its vertices in a chart that
    already has it (in place). Its UV triangle then has zero area, covers no texel and
    cannot fold."""
    placed = np.flatnonzero(chart >= 0)
    corner_uv = np.full(F.max() + 1, -1, dtype=np.int64)
    corner_chart = np.full(F.max() + 1, -1, dtype=np.int64)
    corner_uv[F[placed].ravel()] = FUV[placed].ravel()
    corner_chart[F[placed].ravel()] = np.repeat(chart[placed], 3)
    cand = corner_uv[F[bad]]  # (d, 3)
    has = cand >= 0
    lonely = bad[~has.any(axis=1)]
    if lonely.size:
        raise MeshError(
            f"{lonely.size} zero-area faces touch no face with area (first: "
            f"{lonely[:10].tolist()}); remove them (e.g. merge close vertices) and retry"
        )
    pick = has.argmax(axis=1)
    rows = np.arange(bad.size)
    FUV[bad] = cand[rows, pick][:, None]
    chart[bad] = corner_chart[F[bad][rows, pick]]
