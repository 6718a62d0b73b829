"""Ray-traced shadow references and the metrics that compare a technique with them.

For the scene's camera, one primary ray per pixel centre finds the visible surface point;
from there a shadow ray (hard shadows) or many rays over the area light (soft shadows)
decide what the light reaches. A point is lit by a light sample when its geometric
normal, turned towards the camera, faces the sample (otherwise it is in its own attached
shadow) and nothing lies between them: the same rule the GPU techniques apply, so a
difference is a shadow error, not a shading convention.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshlab_vis.defaults import SHADOWS
from meshlab_vis.geometry.normals import face_normals
from meshlab_vis.geometry.rays import RayScene
from meshlab_vis.geometry.tangents import perpendicular_frame
from meshlab_vis.progress import Progress, silent
from meshlab_vis.render.shadow_scene import ShadowScene

#: Shadow-ray origins move off the surface by this fraction of the scene diagonal, so a
#: ray does not hit the triangle it starts on.
RAY_OFFSET_REL = 2e-5


@dataclass(frozen=True)
class SurfaceHits:
    """The visible surface behind every pixel.

    Attributes
    ----------
    covered : (h, w) bool
        A surface is visible in the pixel.
    points : (h, w, 3) float
        Visible point (undefined where not covered).
    normals : (h, w, 3) float
        Unit geometric normal turned towards the camera.
    owner : (h, w) int
        Index of the scene mesh seen, -1 where not covered.
    """

    covered: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    owner: np.ndarray


def ray_scene(scene: ShadowScene) -> RayScene:
    """The scene's BVH (built once per geometry and cached on the scene)."""
    if "rays" not in scene._cache:
        V, F, _ = scene.combined()
        scene._cache["rays"] = RayScene(V, F)
    return scene._cache["rays"]


def surface_hits(scene: ShadowScene, size: tuple[int, int]) -> SurfaceHits:
    """Trace one primary ray per pixel centre; ``size`` is (width, height) in pixels."""
    V, F, owner = scene.combined()
    rs = ray_scene(scene)
    origin, dirs = scene.camera.pixel_rays(size)
    h, w = dirs.shape[:2]
    d = dirs.reshape(-1, 3)
    hits = rs.intersect(np.broadcast_to(origin, d.shape), d)
    covered = hits.hit
    f = hits.face[covered]
    u = hits.u[covered].astype(np.float64)[:, None]
    v = hits.v[covered].astype(np.float64)[:, None]
    # Barycentric reconstruction is exact to float64; origin + t d would carry float32 t.
    pts = (1 - u - v) * V[F[f, 0]] + u * V[F[f, 1]] + v * V[F[f, 2]]
    n = face_normals(V, F[f])
    flip = np.sum(n * d[covered], axis=1) > 0
    n[flip] *= -1
    points = np.zeros((h * w, 3))
    normals = np.zeros((h * w, 3))
    points[covered] = pts
    normals[covered] = n
    own = np.full(h * w, -1)
    own[covered] = owner[f]
    return SurfaceHits(covered.reshape(h, w), points.reshape(h, w, 3), normals.reshape(h, w, 3),
                       own.reshape(h, w))


def hard_shadow_mask(scene: ShadowScene, size: tuple[int, int], hits: SurfaceHits | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Exact hard-shadow mask of the scene's point or directional light.

    Returns
    -------
    lit : (h, w) bool
        The light reaches the visible point (False where not covered).
    covered : (h, w) bool
    """
    hits = hits or surface_hits(scene, size)
    cov = hits.covered.ravel()
    p = hits.points.reshape(-1, 3)[cov]
    n = hits.normals.reshape(-1, 3)[cov]
    dirs, dist = scene.light.to_light(p)
    facing = np.sum(dirs * n, axis=1) > 0
    eps = RAY_OFFSET_REL * scene.diagonal()
    o = p + eps * n
    tfar = np.where(np.isfinite(dist), dist - eps, 1e30)
    occluded = np.zeros(p.shape[0], bool)
    occluded[facing] = ray_scene(scene).occluded(o[facing], dirs[facing], tfar[facing])
    lit = np.zeros(cov.size, bool)
    lit[cov] = facing & ~occluded
    return lit.reshape(hits.covered.shape), hits.covered


def _cone_samples(n_side: int, rng: np.random.Generator, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Jittered stratified (u1, u2) in [0, 1)^2: n_side^2 samples for each of k pixels.

    Returns u1, u2 : (k, n_side^2) float.
    """
    i, j = np.meshgrid(np.arange(n_side), np.arange(n_side), indexing="ij")
    base1 = i.ravel()[None, :]
    base2 = j.ravel()[None, :]
    u1 = (base1 + rng.random((k, base1.size))) / n_side
    u2 = (base2 + rng.random((k, base2.size))) / n_side
    return u1, u2


def area_light_visibility(scene: ShadowScene, size: tuple[int, int], *, samples: int = SHADOWS.mc_samples, seed: int = 0,
                          hits: SurfaceHits | None = None, progress: Progress | None = None,
                          batch_rays: int = 1 << 22) -> tuple[np.ndarray, np.ndarray]:
    """Monte Carlo visibility of the scene's spherical area light at every pixel.

    The visibility is the fraction of the light's solid angle, seen from the point, that
    is unoccluded and above the point's horizon. Samples are stratified (jittered grid
    over the cone of directions towards the light sphere), so the error falls faster than
    1/sqrt(samples); :func:`monte_carlo_error` measures it.

    Parameters
    ----------
    samples : int
        Rays per pixel, rounded to a square number.
    batch_rays : int
        Rays traced per batch (memory: about 40 bytes per ray).

    Returns
    -------
    visibility : (h, w) float in [0, 1] (0 where not covered)
    covered : (h, w) bool
    """
    light = scene.light
    if light.kind != "spot" or light.radius <= 0:
        raise ValueError("area_light_visibility needs a spot light with radius > 0")
    progress = progress or silent()
    hits = hits or surface_hits(scene, size)
    cov = hits.covered.ravel()
    p = hits.points.reshape(-1, 3)[cov]
    n = hits.normals.reshape(-1, 3)[cov]
    n_side = max(1, int(round(np.sqrt(samples))))
    m = n_side * n_side
    rng = np.random.default_rng(seed)
    rs = ray_scene(scene)
    eps = RAY_OFFSET_REL * scene.diagonal()
    centre = np.asarray(light.position, float)
    R = light.radius
    vis = np.empty(p.shape[0])
    step = max(1, batch_rays // m)
    for a in range(0, p.shape[0], step):  # batches of pixels, vectorized inside
        progress.update(a / max(1, p.shape[0]))
        b = min(a + step, p.shape[0])
        pa, na = p[a:b], n[a:b]
        to_c = centre - pa
        dist = np.linalg.norm(to_c, axis=1)
        axis = to_c / dist[:, None]
        cos_max = np.sqrt(np.clip(1.0 - (R / dist) ** 2, 0.0, 1.0))
        u1, u2 = _cone_samples(n_side, rng, b - a)
        cos_t = 1.0 - u1 * (1.0 - cos_max[:, None])
        sin_t = np.sqrt(np.clip(1.0 - cos_t**2, 0.0, 1.0))
        phi = 2.0 * np.pi * u2
        # Per-pixel frame around the axis: the common frame turned half about the axis,
        # as the light's disk samples use it (Light.disk_samples).
        e1, e2 = (-v for v in perpendicular_frame(axis))
        # float32 from here: these are the big (pixels x samples x 3) arrays.
        cos_t, sin_t, phi = cos_t.astype(np.float32), sin_t.astype(np.float32), phi.astype(np.float32)
        axis, e1, e2 = axis.astype(np.float32), e1.astype(np.float32), e2.astype(np.float32)
        d = (cos_t[..., None] * axis[:, None, :]
             + (sin_t * np.cos(phi))[..., None] * e1[:, None, :]
             + (sin_t * np.sin(phi))[..., None] * e2[:, None, :])
        # Distance to the near side of the light sphere along each direction.
        disc = np.clip(R**2 - dist[:, None] ** 2 * sin_t**2, 0.0, None)
        tfar = dist[:, None] * cos_t - np.sqrt(disc) - eps
        above = np.einsum("kmc,kc->km", d, na) > 0
        o = np.broadcast_to((pa + eps * na)[:, None, :], d.shape)
        sel = above.ravel()
        occ = np.ones(sel.size, bool)
        occ[sel] = rs.occluded(o.reshape(-1, 3)[sel], d.reshape(-1, 3)[sel], tfar.ravel()[sel])
        vis[a:b] = 1.0 - occ.reshape(b - a, m).mean(axis=1)
    out = np.zeros(cov.size)
    out[cov] = vis
    return out.reshape(hits.covered.shape), hits.covered


def monte_carlo_error(estimate: np.ndarray, other: np.ndarray, covered: np.ndarray) -> dict:
    """The error of a Monte Carlo estimate, from a second independent one.

    Two estimates with independent errors e1, e2 of equal spread differ by e1 - e2, whose
    spread is sqrt(2) times that of one: their mean absolute difference over sqrt(2)
    measures the estimator's own mean error (overall and in the penumbra, as
    :func:`visibility_error`).
    """
    err = visibility_error(estimate, covered, other, covered)
    return {k: (v / np.sqrt(2.0) if k != "penumbra_pixels" else v) for k, v in err.items()}


# --------------------------------------------------------------------------- metrics


def edge_band(mask: np.ndarray, covered: np.ndarray, radius: int) -> np.ndarray:
    """Covered pixels within ``radius`` pixels (Chebyshev) of a lit/shadow boundary.

    Parameters
    ----------
    mask : (h, w) bool
    covered : (h, w) bool
    radius : int, pixels

    Returns
    -------
    (h, w) bool
    """
    from scipy.ndimage import binary_dilation

    m = mask & covered
    edge = np.zeros_like(m)
    # A boundary pixel has a covered 4-neighbour of the other class.
    for axis in (0, 1):
        a = np.swapaxes(m, 0, axis)
        c = np.swapaxes(covered, 0, axis)
        e = np.swapaxes(edge, 0, axis)
        diff = (a[1:] != a[:-1]) & c[1:] & c[:-1]
        e[1:] |= diff
        e[:-1] |= diff
    if radius > 0:
        edge = binary_dilation(edge, structure=np.ones((3, 3), bool), iterations=radius)
    return edge & covered


@dataclass(frozen=True)
class MaskError:
    """Misclassified pixels of a hard-shadow mask against the reference.

    ``overall``: fraction of the pixels covered in both images; ``edge``: fraction within
    ``band`` pixels of a reference shadow edge; ``coverage_mismatch``: pixels covered in
    one image only (rasterization vs ray casting at silhouettes), excluded from both.
    """

    overall: float
    edge: float
    band: int
    pixels: int
    edge_pixels: int
    coverage_mismatch: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def mask_error(lit: np.ndarray, covered: np.ndarray, ref_lit: np.ndarray, ref_covered: np.ndarray,
               band: int = 3) -> MaskError:
    """Compare a binary lit mask with the ray-traced one.

    Parameters
    ----------
    lit, covered : (h, w) bool
        The technique's mask and coverage.
    ref_lit, ref_covered : (h, w) bool
        The reference's.
    band : int, pixels
        Half-width of the band around reference shadow edges.
    """
    both = covered & ref_covered
    wrong = (lit != ref_lit) & both
    near = edge_band(ref_lit, both, band)
    n = int(both.sum())
    ne = int(near.sum())
    return MaskError(
        overall=float(wrong.sum() / max(n, 1)),
        edge=float((wrong & near).sum() / max(ne, 1)),
        band=band,
        pixels=n,
        edge_pixels=ne,
        coverage_mismatch=float((covered != ref_covered).sum() / max(int(ref_covered.sum()), 1)),
    )


def visibility_error(vis: np.ndarray, covered: np.ndarray, ref_vis: np.ndarray, ref_covered: np.ndarray) -> dict:
    """Mean absolute visibility error, over all covered pixels and in the penumbra.

    The penumbra is where the reference is strictly between 0.02 and 0.98.

    Returns
    -------
    dict with ``mae``, ``mae_penumbra``, ``max`` and ``penumbra_pixels``.
    """
    both = covered & ref_covered
    err = np.abs(vis - ref_vis)[both]
    pen = both & (ref_vis > 0.02) & (ref_vis < 0.98)
    return {
        "mae": float(err.mean()) if err.size else 0.0,
        "mae_penumbra": float(np.abs(vis - ref_vis)[pen].mean()) if pen.any() else 0.0,
        "max": float(err.max()) if err.size else 0.0,
        "penumbra_pixels": int(pen.sum()),
    }
