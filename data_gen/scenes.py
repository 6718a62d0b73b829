"""Shadow scenes: the sweep scene and two scenes whose shadows are known in closed form.

* :func:`sweep_scene`: the bunny (self-shadowing, fine detail), a fence (thin casters)
  and a sphere over a ground plane, under a directional or spot light.
* :func:`square_occluder_scene`: a tilted square slab over a plane under a directional
  light; the shadow is the parallelogram-like convex hull of the slab's corners projected
  along the light (:func:`square_shadow_mask`).
* :func:`sphere_area_light_scene`: a sphere over a plane under a spherical light; the
  visibility on the plane is one minus the overlap of two spherical caps
  (:func:`sphere_penumbra`).

Every caster is a closed 2-manifold (boxes, icospheres, the closed bunny) so shadow
volumes apply; the ground plane only receives.
"""

from __future__ import annotations

import numpy as np

from data_gen.default_model import bunny_path
from meshlab_vis.analysis.shadow_reference import surface_hits
from meshlab_vis.io.read import load_mesh
from meshlab_vis.mesh import Mesh, as_mesh
from meshlab_vis.render.light import Light
from meshlab_vis.render.shadow_scene import Camera, SceneMesh, ShadowScene

GROUND_COLOR = (0.85, 0.85, 0.80)


def box(lo, hi) -> Mesh:
    """An axis-aligned closed box, outward-facing triangles (12 faces)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    V = np.array([[x, y, z] for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])])
    F = np.array([
        [0, 2, 1], [1, 2, 3],  # z = lo
        [4, 5, 6], [5, 7, 6],  # z = hi
        [0, 1, 4], [1, 5, 4],  # y = lo
        [2, 6, 3], [3, 6, 7],  # y = hi
        [0, 4, 2], [2, 4, 6],  # x = lo
        [1, 3, 5], [3, 7, 5],  # x = hi
    ])
    return as_mesh(V, F)


def merge(*meshes: Mesh) -> Mesh:
    """Concatenate meshes into one (components stay separate)."""
    V, F, base = [], [], 0
    for m in meshes:
        V.append(m.V)
        F.append(m.F + base)
        base += m.n_vertices
    return as_mesh(np.concatenate(V), np.concatenate(F))


def transform(mesh: Mesh, rotation=np.eye(3), translation=(0.0, 0.0, 0.0), scale: float = 1.0) -> Mesh:
    """``scale * R @ v + t`` for every vertex."""
    return as_mesh(scale * mesh.V @ np.asarray(rotation, float).T + np.asarray(translation, float), mesh.F)


def ground(half: float = 2.0) -> Mesh:
    """The square z = 0, [-half, half]^2, facing +z (two triangles)."""
    V = np.array([[-half, -half, 0.0], [half, -half, 0.0], [half, half, 0.0], [-half, half, 0.0]])
    return as_mesh(V, np.array([[0, 1, 2], [0, 2, 3]]))


def icosphere(subdivisions: int = 4, radius: float = 1.0, center=(0.0, 0.0, 0.0)) -> Mesh:
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return as_mesh(np.asarray(s.vertices) + np.asarray(center, float), np.asarray(s.faces))


def fence(x0: float, x1: float, y: float, height: float, bars: int = 9, bar: float = 0.02,
          rails: int = 2) -> Mesh:
    """Vertical bars of square section ``bar`` from x0 to x1 at ``y``, joined by rails."""
    parts = []
    for x in np.linspace(x0, x1, bars):
        parts.append(box((x - bar / 2, y - bar / 2, 0.0), (x + bar / 2, y + bar / 2, height)))
    for z in np.linspace(height * 0.3, height * 0.85, rails):
        parts.append(box((x0 - bar, y - bar * 0.4, z - bar * 0.4), (x1 + bar, y + bar * 0.4, z + bar * 0.4)))
    return merge(*parts)


def bunny(size: float = 1.0, position=(0.0, 0.0)) -> Mesh:
    """The Stanford bunny (56k faces, closed), z up, ``size`` tall, standing at z = 0."""
    m = load_mesh(bunny_path())
    # The file is y-up: rotate +90 degrees about x so that y becomes z.
    R = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    V = m.V @ R.T
    lo, hi = V.min(0), V.max(0)
    s = size / (hi[2] - lo[2])
    c = 0.5 * (lo + hi)
    V = (V - [c[0], c[1], lo[2]]) * s + [position[0], position[1], 0.0]
    return as_mesh(V, m.F)


# --------------------------------------------------------------------------- the sweep scene


def sweep_scene(light_kind: str = "directional", area_radius: float = 0.0) -> ShadowScene:
    """Bunny, fence and sphere over a ground plane.

    ``light_kind="spot"`` puts a spot (point) light at the same direction, 4.5 units away;
    ``area_radius > 0`` makes it a spherical area light of that radius.
    """
    meshes = (
        SceneMesh("ground", ground(1.6), GROUND_COLOR, casts=False),
        SceneMesh("bunny", bunny(0.9, (-0.25, 0.15)), (0.85, 0.65, 0.45)),
        SceneMesh("fence", fence(-0.9, 0.9, -0.55, 0.45, bars=15, bar=0.025), (0.55, 0.55, 0.6)),
        SceneMesh("sphere", icosphere(4, 0.22, (0.65, 0.35, 0.45)), (0.5, 0.6, 0.85)),
    )
    direction = np.array([0.45, -0.55, 1.0])
    direction /= np.linalg.norm(direction)
    target = (0.0, 0.0, 0.25)
    if light_kind == "directional":
        light = Light("directional", tuple(np.add(target, direction)), target)
    else:
        light = Light("spot", tuple(np.add(target, 4.5 * direction)), target, cone_angle=24.0, radius=area_radius)
    camera = Camera(position=(1.2, -3.6, 2.5), focal_point=(0.0, 0.0, 0.3), view_up=(0.0, 0.0, 1.0),
                    view_angle=32.0, clipping_range=(1.0, 12.0))
    return ShadowScene(meshes, light, camera, name="sweep")


# --------------------------------------------------------------------------- analytic scenes


def _rot_x(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def square_occluder_scene(*, side: float = 0.6, height: float = 0.5, tilt: float = 25.0,
                          thickness: float = 0.02, light_direction=(0.35, 0.25, 1.0)) -> ShadowScene:
    """A square slab (side x side x thickness), tilted about x, centred ``height`` above
    the plane z = 0, under a directional light from ``light_direction``."""
    slab = box((-side / 2, -side / 2, -thickness / 2), (side / 2, side / 2, thickness / 2))
    slab = transform(slab, _rot_x(tilt), (0.0, 0.0, height))
    d = np.asarray(light_direction, float)
    d /= np.linalg.norm(d)
    meshes = (SceneMesh("ground", ground(1.5), GROUND_COLOR, casts=False),
              SceneMesh("square", slab, (0.6, 0.6, 0.7)))
    light = Light("directional", tuple(d), (0.0, 0.0, 0.0))
    camera = Camera(position=(0.3, -2.4, 2.4), focal_point=(-0.1, -0.05, 0.1), view_up=(0.0, 0.0, 1.0),
                    view_angle=35.0, clipping_range=(0.5, 8.0))
    return ShadowScene(meshes, light, camera, name="square")


def camera_in_shadow(scene: ShadowScene) -> ShadowScene:
    """:func:`square_occluder_scene` seen from inside the square's shadow (below the
    slab, on the line towards the light), looking out over the ground."""
    L = scene.light.direction
    slab = scene.meshes[1].mesh
    centre = 0.5 * (slab.V.max(0) + slab.V.min(0))
    eye = centre - 0.5 * centre[2] * L / L[2]
    return scene.with_camera(Camera(tuple(eye), (0.9, -0.9, 0.0), (0.0, 0.0, 1.0), 60.0, (0.01, 8.0)))


def _convex_hull_2d(p: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull of (k, 2) points (monotone chain over 8 points)."""
    from scipy.spatial import ConvexHull

    return p[ConvexHull(p).vertices]


def square_shadow_mask(scene: ShadowScene, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """The exact shadow of :func:`square_occluder_scene` on its ground plane.

    Camera rays meet the plane z = 0 in closed form; a ground point is lit unless it lies
    inside the slab's shadow: the convex hull of its 8 corners projected along the light.

    Returns
    -------
    lit : (h, w) bool
        Only meaningful where ``ground`` is True.
    ground : (h, w) bool
        Pixels whose camera ray reaches the ground plane before the slab's bounding box
        (pixels that see the slab itself are excluded from the comparison).
    """
    slab = scene.meshes[1].mesh
    half = float(np.abs(scene.meshes[0].mesh.V[:, 0]).max())
    L = scene.light.direction
    corners = slab.V
    proj = corners[:, :2] - corners[:, 2:3] * L[:2] / L[2]
    hull = _convex_hull_2d(proj)
    origin, dirs = scene.camera.pixel_rays(size)
    t = -origin[2] / dirs[..., 2]
    p = origin + t[..., None] * dirs
    on_plane = (t > 0) & (np.abs(p[..., 0]) <= half) & (np.abs(p[..., 1]) <= half)
    # Pixels that could see the slab: rays passing its bounding box before the ground.
    lo, hi = corners.min(0), corners.max(0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = (lo - origin) / dirs
        t1 = (hi - origin) / dirs
    tmin = np.nanmax(np.minimum(t0, t1), axis=-1)
    tmax = np.nanmin(np.maximum(t0, t1), axis=-1)
    sees_box = (tmax >= tmin) & (tmin < t)
    # Inside a CCW convex polygon: left of every edge.
    q = p[..., :2]
    inside = np.ones(q.shape[:-1], bool)
    for a, b in zip(hull, np.roll(hull, -1, axis=0)):  # the hull's 4-8 edges, not pixels
        e = b - a
        inside &= (e[0] * (q[..., 1] - a[1]) - e[1] * (q[..., 0] - a[0])) >= 0
    return ~inside, on_plane & ~sees_box


def sphere_area_light_scene(*, radius: float = 0.3, height: float = 0.7, light_radius: float = 0.35,
                            light_height: float = 2.5, light_offset: float = 0.4,
                            subdivisions: int = 5) -> ShadowScene:
    """A sphere over the plane z = 0 under a spherical area light (a spot light)."""
    meshes = (SceneMesh("ground", ground(1.5), GROUND_COLOR, casts=False),
              SceneMesh("sphere", icosphere(subdivisions, radius, (0.0, 0.0, height)), (0.5, 0.6, 0.85)))
    light = Light("spot", (light_offset, 0.0, light_height), (0.0, 0.0, 0.0), cone_angle=40.0, radius=light_radius)
    camera = Camera(position=(0.0, -2.2, 2.6), focal_point=(-0.15, 0.0, 0.1), view_up=(0.0, 0.0, 1.0),
                    view_angle=35.0, clipping_range=(0.5, 8.0))
    return ShadowScene(meshes, light, camera, name="sphere_area")


def cap_overlap(a1: np.ndarray, a2: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Solid angle of the intersection of two spherical caps, steradians.

    Parameters
    ----------
    a1, a2 : (k,) float, radians
        Angular radii of the caps (each < pi / 2).
    g : (k,) float, radians
        Angle between their axes.
    """
    a1, a2, g = np.broadcast_arrays(np.asarray(a1, float), np.asarray(a2, float), np.asarray(g, float))
    out = np.zeros(a1.shape)
    small = np.minimum(a1, a2)
    inside = g <= np.abs(a1 - a2)
    out[inside] = 2 * np.pi * (1 - np.cos(small[inside]))
    part = ~inside & (g < a1 + a2)
    x1, x2, y = a1[part], a2[part], g[part]
    c1, c2, cg = np.cos(x1), np.cos(x2), np.cos(y)
    s1, s2, sg = np.sin(x1), np.sin(x2), np.sin(y)
    # The lune between the two boundary circles: its vertex angle at the intersection
    # points and the two circular arcs (Gauss-Bonnet on the unit sphere).
    t0 = np.arccos(np.clip((cg - c1 * c2) / (s1 * s2), -1, 1))
    t1 = np.arccos(np.clip((c2 - cg * c1) / (sg * s1), -1, 1))
    t2 = np.arccos(np.clip((c1 - cg * c2) / (sg * s2), -1, 1))
    out[part] = 2 * (np.pi - t0 - t1 * c1 - t2 * c2)
    return out


def sphere_penumbra(scene: ShadowScene, points: np.ndarray) -> np.ndarray:
    """Exact visibility of the spherical light at points of the ground plane, (k,).

    The light's solid angle seen from x is a cap of angular radius asin(R / |P - x|), the
    occluder's a cap of asin(r / |c - x|); the visible fraction is
    ``1 - overlap / cap(light)``. (The tessellated sphere is smaller than its
    circumscribed radius by at most a small fraction of an edge.)
    """
    sphere = scene.meshes[1].mesh
    c = 0.5 * (sphere.V.max(0) + sphere.V.min(0))
    r = float(np.linalg.norm(sphere.V - c, axis=1).mean())
    P = np.asarray(scene.light.position, float)
    R = scene.light.radius
    dl = P - points
    do = c - points
    nl = np.linalg.norm(dl, axis=1)
    no = np.linalg.norm(do, axis=1)
    a_light = np.arcsin(np.clip(R / nl, 0, 1))
    a_occ = np.arcsin(np.clip(r / no, 0, 1))
    g = np.arccos(np.clip(np.sum(dl * do, axis=1) / (nl * no), -1, 1))
    return 1.0 - cap_overlap(a_light, a_occ, g) / (2 * np.pi * (1 - np.cos(a_light)))


def sphere_penumbra_image(scene: ShadowScene, size: tuple[int, int]):
    """The exact visibility at every ground pixel of :func:`sphere_area_light_scene`.

    Returns
    -------
    hits : SurfaceHits
        The visible surface (reusable by the Monte Carlo reference).
    ground : (h, w) bool
        Pixels that see the ground plane.
    truth : (h, w) float
        :func:`sphere_penumbra` there, 0 elsewhere.
    """

    hits = surface_hits(scene, size)
    ground_px = hits.owner == 0
    truth = np.zeros(ground_px.shape)
    truth[ground_px] = sphere_penumbra(scene, hits.points[ground_px])
    return hits, ground_px, truth
