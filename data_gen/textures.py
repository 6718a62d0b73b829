"""Seeded procedural textures and the meshes the material gallery compares with.

Maps are indexed ``[y, x]`` with y growing with v (as ``meshlab_vis.bake``), values in
[0, 1]. Height fields are quantized to 8 bits here, so a texture (which is 8-bit) and
the reference geometry built from the same array see exactly the same heights. Every
texture tiles: its left and right (top and bottom) edges continue each other.
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.geometry.normals import vertex_normals
from meshlab_vis.mesh import Mesh, as_mesh


def quantize8(values: np.ndarray) -> np.ndarray:
    """Values in [0, 1] rounded to the 256 levels of an 8-bit texture, float64."""
    return np.round(np.clip(values, 0.0, 1.0) * 255.0) / 255.0


def _texel_grid(res: int) -> tuple[np.ndarray, np.ndarray]:
    """Texel-centre coordinates (u, v), each (res, res), in [0, 1)."""
    t = (np.arange(res) + 0.5) / res
    u, v = np.meshgrid(t, t, indexing="xy")
    return u, v


def _smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _periodic_noise(res: int, cells: int, rng: np.random.Generator) -> np.ndarray:
    """Smooth value noise in [0, 1] with period 1 (bicubic blend of a cells^2 lattice)."""
    lattice = rng.uniform(size=(cells, cells))
    x = np.arange(res) * cells / res
    i0 = np.floor(x).astype(int)
    f = _smoothstep(0.0, 1.0, x - i0)
    i1 = (i0 + 1) % cells
    i0 %= cells
    rows = lattice[i0] * (1 - f)[:, None] + lattice[i1] * f[:, None]  # (res, cells)
    return rows[:, i0] * (1 - f)[None, :] + rows[:, i1] * f[None, :]


def bricks(res: int = 256, *, rows: int = 4, columns: int = 2, mortar: float = 0.06, bevel: float = 0.04,
           seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A running-bond brick wall.

    Returns
    -------
    height : (res, res) float in [0, 1], 8-bit levels; bricks near 1 (bevelled, slightly
        uneven), mortar joints at 0.25.
    albedo : (res, res, 3) float, brick reds varying per brick, grey mortar.
    """
    rng = np.random.default_rng(seed)
    u, v = _texel_grid(res)
    row = np.floor(v * rows).astype(int)
    shifted = u * columns + 0.5 * (row % 2)  # every other row offset by half a brick
    col = np.floor(shifted).astype(int) % columns
    fu = shifted - np.floor(shifted)
    fv = v * rows - row
    # Distance to the brick's edge, in units of the brick height (1 / rows).
    edge = np.minimum(np.minimum(fu, 1 - fu) * rows / columns, np.minimum(fv, 1 - fv))
    face = _smoothstep(mortar / 2, mortar / 2 + bevel, edge)
    brick_id = row * columns + col
    tilt = rng.uniform(-0.06, 0.06, size=rows * columns)
    level = 0.9 + rng.uniform(-0.05, 0.05, size=rows * columns)
    grain = _periodic_noise(res, 32, rng)
    top = level[brick_id] + tilt[brick_id] * (fu - 0.5) + 0.05 * (grain - 0.5)
    height = quantize8(0.25 + face * (top - 0.25))
    tint = rng.uniform(0.85, 1.15, size=rows * columns)
    brick_rgb = np.array([0.62, 0.27, 0.18]) * tint[brick_id][..., None] * (0.9 + 0.2 * grain[..., None])
    albedo = face[..., None] * brick_rgb + (1 - face[..., None]) * np.array([0.72, 0.70, 0.66])
    return height, np.clip(albedo, 0.0, 1.0)


def stones(res: int = 256, *, count: int = 24, gap: float = 0.012, seed: int = 1) -> np.ndarray:
    """Rounded cobblestones: a periodic Voronoi pattern of domes, (res, res) float in [0, 1]."""
    rng = np.random.default_rng(seed)
    sites = rng.uniform(size=(count, 2))
    u, v = _texel_grid(res)
    p = np.stack([u, v], axis=-1).reshape(-1, 1, 2)
    d = p - sites[None]
    d -= np.round(d)  # the nearest periodic copy of each site
    dist = np.sqrt(np.sum(d * d, axis=2))
    order = np.sort(dist, axis=1)
    # Half the difference to the second-nearest site ~ distance to the cell's border.
    border = ((order[:, 1] - order[:, 0]) / 2).reshape(res, res)
    scale = 0.5 / np.sqrt(count)
    dome = np.sqrt(np.clip(1.0 - (1.0 - np.clip((border - gap) / scale, 0.0, 1.0)) ** 2, 0.0, 1.0))
    height = 0.15 + 0.85 * dome * (border > gap)
    return quantize8(height)


def bush(res: int = 256, *, leaves: int = 140, seed: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """A bush cut-out: leaf ellipses scattered around a stem.

    Returns
    -------
    alpha : (res, res) float, 1 on leaves and the stem, 0 elsewhere (soft one-texel rims).
    albedo : (res, res, 3) float, greens per leaf, brown stem.
    """
    rng = np.random.default_rng(seed)
    u, v = _texel_grid(res)
    alpha = np.zeros((res, res))
    albedo = np.zeros((res, res, 3))
    # Leaf centres in a rounded crown over the stem.
    r = 0.36 * np.sqrt(rng.uniform(size=leaves))
    a = rng.uniform(0, 2 * np.pi, size=leaves)
    cu, cv = 0.5 + r * np.cos(a), 0.58 + 0.9 * r * np.sin(a)
    angle = rng.uniform(0, np.pi, size=leaves)
    length = rng.uniform(0.035, 0.06, size=leaves)
    green = np.array([0.16, 0.42, 0.12]) * rng.uniform(0.7, 1.3, size=(leaves, 1))
    texel = 1.0 / res
    for k in range(leaves):
        du, dv = u - cu[k], v - cv[k]
        x = (du * np.cos(angle[k]) + dv * np.sin(angle[k])) / length[k]
        y = (-du * np.sin(angle[k]) + dv * np.cos(angle[k])) / (0.45 * length[k])
        inside = np.clip((1.0 - np.sqrt(x * x + y * y)) * length[k] / texel * 0.45, 0.0, 1.0)
        albedo = albedo * (1 - inside[..., None]) + inside[..., None] * green[k]
        alpha = np.maximum(alpha, inside)
    stem = np.clip((0.02 - np.abs(u - 0.5 - 0.03 * np.sin(9 * v))) / texel, 0.0, 1.0) * (v < 0.55)
    albedo = albedo * (1 - stem[..., None]) + stem[..., None] * np.array([0.35, 0.22, 0.12])
    alpha = np.maximum(alpha, stem)
    return alpha, np.clip(albedo, 0.0, 1.0)


def specular_mask(res: int = 256, *, spots: int = 12, seed: int = 3) -> np.ndarray:
    """Wet patches on a dry surface: soft periodic blobs, (res, res) float in [0, 1]
    (1 = fully specular)."""
    rng = np.random.default_rng(seed)
    noise = _periodic_noise(res, 6, rng) * 0.6 + _periodic_noise(res, 12, rng) * 0.4
    threshold = np.quantile(noise, 1.0 - min(0.9, spots / 30.0))
    return _smoothstep(threshold - 0.03, threshold + 0.03, noise)


def ramp(res: int = 256) -> np.ndarray:
    """A linear height ramp along u: texel x holds x / (res - 1) (exact 8-bit levels when
    res = 256), (res, res)."""
    return np.broadcast_to(np.arange(res) / (res - 1.0), (res, res)).copy()


def height_gradient(height: np.ndarray, *, tiles: float = 1.0, wrap: bool = True) -> np.ndarray:
    """(dh/du, dh/dv) of a height map per unit of the mesh's uv by central differences one
    texel apart, as the shaders take them; (h, w, 2)."""
    res_v, res_u = height.shape
    if wrap:
        du = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) * (res_u / 2.0)
        dv = (np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) * (res_v / 2.0)
    else:
        du = np.gradient(height, 1.0 / res_u, axis=1)
        dv = np.gradient(height, 1.0 / res_v, axis=0)
    return np.stack([du, dv], axis=-1) * tiles


def height_normals(height: np.ndarray, depth: float, world_per_uv: float, *, tiles: float = 1.0,
                   wrap: bool = True) -> np.ndarray:
    """Tangent-space unit normals (h, w, 3) of the surface z = depth * h on a flat mesh
    whose uv unit is ``world_per_uv`` long: n = normalize(-dz/dx, -dz/dy, 1)."""
    g = height_gradient(height, tiles=tiles, wrap=wrap) * (depth / world_per_uv)
    n = np.concatenate([-g, np.ones(height.shape + (1,))], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def sample_bilinear(texels: np.ndarray, uv: np.ndarray, *, wrap: bool = True) -> np.ndarray:
    """Sample a map at uv (k, 2) as OpenGL's linear filter does (texel centres at
    (i + 1/2) / res; repeat or clamp-to-edge). Returns (k,) or (k, c)."""
    res_v, res_u = texels.shape[:2]
    x = uv[:, 0] * res_u - 0.5
    y = uv[:, 1] * res_v - 0.5
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = x - x0, y - y0

    def at(iy, ix):
        if wrap:
            return texels[iy % res_v, ix % res_u]
        return texels[np.clip(iy, 0, res_v - 1), np.clip(ix, 0, res_u - 1)]

    if texels.ndim == 3:
        fx, fy = fx[:, None], fy[:, None]
    top = at(y0, x0) * (1 - fx) + at(y0, x0 + 1) * fx
    bottom = at(y0 + 1, x0) * (1 - fx) + at(y0 + 1, x0 + 1) * fx
    return top * (1 - fy) + bottom * fy


def tile_plane(n: int = 1, half: float = 1.0) -> Mesh:
    """The square z = 0 over [-half, half]^2 as an n x n grid, uv = (x, y) mapped to
    [0, 1]^2 (tangent +x, bitangent +y, normal +z). Exactly flat: VTK's built-in shadow
    pass needs some other geometry in the scene to cast anything."""
    t = np.linspace(-half, half, n + 1)
    x, y = np.meshgrid(t, t, indexing="xy")
    V = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
    v00 = (j * (n + 1) + i).ravel()
    F = np.concatenate([np.column_stack([v00, v00 + 1, v00 + n + 2]), np.column_stack([v00, v00 + n + 2, v00 + n + 1])])
    uv = (V[:, :2] + half) / (2 * half)
    return as_mesh(V, F, N=np.tile([0.0, 0.0, 1.0], (len(V), 1)), UV=uv, FUV=F.copy())


def relief_mesh(height: np.ndarray, depth: float, *, n: int = 256, half: float = 1.0, tiles: float = 1.0,
                top: float = 1.0) -> Mesh:
    """True displaced geometry: the n x n grid of :func:`tile_plane` with z = depth (h - top),
    h sampled bilinearly (as the GPU filters the map) at uv * tiles; normals from the
    displaced mesh itself. ``top = 1`` carves the relief below the plane (as parallax and
    relief mapping assume); uvs are kept for colour maps."""
    plane = tile_plane(n, half)
    h = sample_bilinear(height, plane.UV * tiles)
    V = plane.V.copy()
    V[:, 2] = depth * (h - top)
    return as_mesh(V, plane.F, N=vertex_normals(V, plane.F), UV=plane.UV, FUV=plane.F.copy())


def crossed_quads(half: float = 1.0, *, base: float = 0.0) -> Mesh:
    """Two vertical quads at 90 degrees through the z axis (the classic billboard bush),
    each with uv [0, 1]^2, standing on z = ``base`` with height 2 * half."""
    quads = []
    for axis in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
        normal = np.cross(axis, [0.0, 0.0, 1.0])
        corners = np.array([[-1, 0], [1, 0], [1, 2], [-1, 2]], dtype=float) * half
        V = corners[:, :1] * axis + (corners[:, 1:] + base) * np.array([0.0, 0.0, 1.0])
        quads.append((V, np.tile(normal, (4, 1))))
    V = np.concatenate([q[0] for q in quads])
    N = np.concatenate([q[1] for q in quads])
    F = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    uv = np.tile([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], (2, 1))
    return as_mesh(V, F, N=N, UV=uv, FUV=F.copy())
