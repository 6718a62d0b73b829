"""Procedural hard cases for simplification and baking (deterministic, seeded).

- :func:`quadruped`: a four-legged animal whose legs and tail are thin (leg radius 2% of
  the body length): a simplifier that ignores topology collapses them first.
- :func:`hand`: a palm with five fingers a finger's width apart.
- :func:`gear`: a CAD part, an extruded gear with a bore: sharp 90-degree creases on
  every rim and tooth, flat faces finely tessellated.
- :func:`many_components`: dozens of separate closed shells of different sizes.
- :func:`z_up`: any mesh turned so its up axis is +Z (scanners and CAD tools' convention).

The organic shapes are implicit: a smooth union of capsules and ellipsoids (signed
distance, metres-free units with the body about 1.5 long), polygonized by marching
cubes, so each is one closed manifold surface with no self-intersection.
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.mesh import Mesh, as_mesh


def _capsule(p: np.ndarray, a, b, r: float) -> np.ndarray:
    """Signed distance of points ``p`` (k, 3) to the capsule a-b of radius ``r``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ab = b - a
    t = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1) - r


def _ellipsoid(p: np.ndarray, c, radii) -> np.ndarray:
    """Approximate signed distance to an axis-aligned ellipsoid (exact on the surface's
    zero set, which is all marching cubes needs)."""
    radii = np.asarray(radii, float)
    q = (p - np.asarray(c, float)) / radii
    k = np.linalg.norm(q, axis=1)
    return (k - 1.0) * radii.min()


def _smooth_union(d: list[np.ndarray], k: float) -> np.ndarray:
    """Polynomial smooth minimum of the distances ``d`` with blend radius ``k``."""
    out = d[0]
    for e in d[1:]:
        h = np.clip(0.5 + 0.5 * (e - out) / k, 0.0, 1.0)
        out = e * (1 - h) + out * h - k * h * (1 - h)
    return out


def _polygonize(sdf, lo, hi, spacing: float) -> Mesh:
    """Marching cubes of the zero set of ``sdf`` over the box ``lo``-``hi``."""
    from skimage.measure import marching_cubes

    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    n = np.ceil((hi - lo) / spacing).astype(int) + 1
    axes = [lo[i] + spacing * np.arange(n[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    values = sdf(grid).reshape(tuple(n))
    V, F, _, _ = marching_cubes(values, level=0.0, spacing=(spacing,) * 3)
    return as_mesh(V + lo, F.astype(np.int64))


def quadruped(spacing: float = 0.008) -> Mesh:
    """A four-legged animal, +Y up, about 1.5 long: body, neck, head, ears, four legs of
    radius 0.03 and a tail of radius 0.015 (``spacing`` is the marching-cubes cell;
    0.008 gives about 90k faces, 0.02 about 15k)."""

    def sdf(p):
        parts = [_ellipsoid(p, (0.0, 0.55, 0.0), (0.45, 0.17, 0.17)),
                 _capsule(p, (0.38, 0.6, 0.0), (0.58, 0.85, 0.0), 0.07),
                 _ellipsoid(p, (0.68, 0.9, 0.0), (0.15, 0.08, 0.08))]
        for sx in (-0.3, 0.3):
            for sz in (-0.09, 0.09):
                parts.append(_capsule(p, (sx, 0.5, sz), (sx + 0.02, 0.03, sz), 0.03))
        parts.append(_capsule(p, (-0.42, 0.6, 0.0), (-0.72, 0.35, 0.0), 0.015))
        for sz in (-0.04, 0.04):
            parts.append(_capsule(p, (0.64, 0.95, sz), (0.6, 1.07, 1.6 * sz), 0.018))
        return _smooth_union(parts, 0.03)

    return _polygonize(sdf, (-0.8, -0.05, -0.25), (0.9, 1.15, 0.25), spacing)


def hand(spacing: float = 0.006) -> Mesh:
    """An open hand, +Y up: a flattened palm and five jointed fingers of radius about 0.04,
    their gaps about one radius wide (``spacing`` 0.006 gives about 60k faces)."""
    fingers = [  # (base x, length, angle from +Y in degrees)
        (-0.165, 0.30, 8.0), (-0.055, 0.36, 2.0), (0.055, 0.34, -3.0), (0.16, 0.27, -9.0)]

    def sdf(p):
        parts = [_ellipsoid(p, (0.0, 0.0, 0.0), (0.24, 0.26, 0.07))]
        for x, length, ang in fingers:
            a = np.radians(ang)
            d = np.array([-np.sin(a), np.cos(a), 0.0])
            base = np.array([x, 0.2, 0.0])
            mid = base + 0.5 * length * d
            bend = np.array([0.0, 0.0, 0.06])  # curled slightly toward the palm
            parts.append(_capsule(p, base, mid, 0.042))
            parts.append(_capsule(p, mid, base + length * d + bend, 0.037))
        thumb0, thumb1 = np.array([0.2, -0.08, 0.02]), np.array([0.36, 0.06, 0.05])
        parts.append(_capsule(p, thumb0, thumb1, 0.048))
        parts.append(_capsule(p, thumb1, (0.45, 0.2, 0.08), 0.042))
        return _smooth_union(parts, 0.02)

    return _polygonize(sdf, (-0.32, -0.3, -0.14), (0.52, 0.62, 0.2), spacing)


def gear(teeth: int = 12, *, segments: int = 6, rings: int = 10, layers: int = 12) -> Mesh:
    """An extruded spur gear with a bore (genus 1), +Z up, outer radius 1, height 0.4.

    Every tooth flank, tip and root is a flat face meeting its neighbours at a sharp crease,
    and both rims are 90-degree creases: a CAD part. ``segments`` subdivides each profile
    edge, ``rings`` the caps radially and ``layers`` the walls, so the flat faces are finely
    tessellated (the defaults give about 23k faces).
    """
    # Profile corners (angle, radius): root, flank up, tip, flank down per tooth.
    pitch = 2 * np.pi / teeth
    corners = []
    for k in range(teeth):
        a = k * pitch
        corners += [(a, 0.8), (a + 0.2 * pitch, 1.0), (a + 0.5 * pitch, 1.0), (a + 0.7 * pitch, 0.8)]
    ang, rad = np.array(corners).T
    pts = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    # Subdivide each profile edge into `segments` pieces (the corners stay exact).
    t = np.arange(segments)[:, None, None] / segments
    outer = (pts[None] * (1 - t) + np.roll(pts, -1, axis=0)[None] * t).transpose(1, 0, 2).reshape(-1, 2)
    theta = np.arctan2(outer[:, 1], outer[:, 0])
    inner = 0.35 * np.column_stack([np.cos(theta), np.sin(theta)])
    n = outer.shape[0]

    def grid(rows: np.ndarray) -> np.ndarray:
        """Quads between consecutive rows of a (r, n) index grid closed around, as triangles."""
        a, b = rows[:-1], rows[1:]
        a1, b1 = np.roll(a, -1, axis=1), np.roll(b, -1, axis=1)
        return np.concatenate([np.stack([a, a1, b1], -1).reshape(-1, 3), np.stack([a, b1, b], -1).reshape(-1, 3)])

    s = np.linspace(0.0, 1.0, rings + 1)[:, None, None]
    cap = inner[None] * (1 - s) + outer[None] * s  # (rings+1, n, 2): bore -> rim
    h = np.linspace(0.0, 0.4, layers + 1)
    blocks, faces, count = [], [], 0

    def add(points: np.ndarray) -> np.ndarray:
        nonlocal count
        blocks.append(points.reshape(-1, 3))
        idx = count + np.arange(points.shape[0] * points.shape[1]).reshape(points.shape[:2])
        count += idx.size
        return idx

    # Caps and walls share their rim rows so the surface is welded.
    bottom = add(np.concatenate([cap, np.zeros(cap.shape[:2] + (1,))], axis=-1))
    top = add(np.concatenate([cap, np.full(cap.shape[:2] + (1,), 0.4)], axis=-1))
    mid_h = h[1:-1]
    outer_wall = add(np.concatenate([np.broadcast_to(outer, (mid_h.size, n, 2)),
                                     np.broadcast_to(mid_h[:, None, None], (mid_h.size, n, 1))], axis=-1))
    inner_wall = add(np.concatenate([np.broadcast_to(inner, (mid_h.size, n, 2)),
                                     np.broadcast_to(mid_h[:, None, None], (mid_h.size, n, 1))], axis=-1))
    faces.append(grid(bottom)[:, ::-1])  # bottom cap faces -Z
    faces.append(grid(top))
    faces.append(grid(np.concatenate([bottom[-1:], outer_wall, top[-1:]])))
    faces.append(grid(np.concatenate([bottom[:1], inner_wall, top[:1]]))[:, ::-1])
    return as_mesh(np.concatenate(blocks), np.concatenate(faces).astype(np.int64))


def many_components(count: int = 40, seed: int = 7, subdivisions: int = 3) -> Mesh:
    """``count`` separate closed shells (spheres and boxes of radius 0.03-0.12) on a
    jittered grid in the unit cube, none touching: a scattered-parts model."""
    import trimesh

    rng = np.random.default_rng(seed)
    side = int(np.ceil(count ** (1 / 3)))
    cell = 1.0 / side
    cells = rng.permutation(side**3)[:count]
    Vs, Fs, base = [], [], 0
    for i, c in enumerate(cells):
        centre = (np.array(np.unravel_index(c, (side,) * 3)) + 0.5) * cell
        radius = rng.uniform(0.03, 0.12) * cell / 0.25
        centre += rng.uniform(-1, 1, 3) * (0.5 * cell - radius) * 0.8
        if i % 3 == 2:
            shape = trimesh.creation.box(extents=(radius * 1.6,) * 3)
            shape = shape.subdivide().subdivide().subdivide()
        else:
            shape = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
        Vs.append(np.asarray(shape.vertices) + centre)
        Fs.append(np.asarray(shape.faces) + base)
        base += len(shape.vertices)
    return as_mesh(np.concatenate(Vs), np.concatenate(Fs).astype(np.int64))


def z_up(mesh: Mesh) -> Mesh:
    """``mesh`` (+Y up) turned a quarter about +X so its up axis is +Z."""
    R = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    return mesh.replace(V=mesh.V @ R.T, N=None if mesh.N is None else mesh.N @ R.T)
