"""The one light type of every renderer, the shadow techniques, the references and the baker.

A :class:`Light` is plain data (numpy only, no VTK), so the GPU views
(:func:`meshlab_vis.render.scene.vtk_light` builds its VTK light), the ray-traced shadow
reference and the light-map baker read the same fields:

* a **spot** light (``position``, aimed at ``focal_point``, ``cone_angle``) is what casts
  shadow-map and shadow-volume shadows; the material views' key light is one
  (:func:`key_light`: VTK's cosine falloff, a dim camera fill);
* a **directional** light comes from ``position - focal_point`` at infinity;
* a **point** light shines from ``position`` in every direction (no cone, no aim): the
  light-map baker's light;
* ``radius > 0`` makes a spot or point light a sphere (an area light: soft shadows);
  ray-traced lighting spreads ``samples`` shadow rays over it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from meshlab_vis.defaults import FRAMING
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.tangents import perpendicular_frame

#: The kinds of :class:`Light`.
KINDS = ("directional", "spot", "point")

#: Intensity of the fill light (along the view) that comes with a material view's key light
#: (:func:`key_light`), and the key light's spot falloff (``defaults.FRAMING``).
KEY_FILL = FRAMING.key_fill
KEY_EXPONENT = FRAMING.key_exponent


def unit_vector(v) -> np.ndarray:
    """``v / |v|`` as float64, (3,).

    Raises
    ------
    OptionError
        ``v`` has zero length or a NaN (a light or camera placed on its focal point).
    """
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    if not np.isfinite(n) or n == 0:
        raise OptionError(f"a direction of zero length or with NaN: {v.tolist()}")
    return v / n


@dataclass(frozen=True)
class Light:
    """A light: directional, spot or point, optionally a sphere (area light).

    Attributes
    ----------
    kind : "directional", "spot" or "point"
        A point light covering the whole scene with a shadow map is a spot light whose
        cone covers the scene.
    position : (3,) float, world units
        Spot and point: the light's position (the sphere's centre). Directional: any
        point on the side the light comes from (only ``position - focal_point`` matters).
    focal_point : (3,) float, world units
        Where a spot or directional light points (unused by a point light).
    cone_angle : float, degrees
        Half-angle of a spot light's cone (< 90; the shadow map covers this cone).
    radius : float, world units
        Radius of a spherical area light centred at ``position`` (0: a point source).
        Only spot and point lights can be area lights.
    samples : int
        Shadow rays per shaded point over an area light in ray-traced lighting (the
        light-map baker). The GPU techniques and the shadow reference take their own
        sample counts.
    intensity : float
        Brightness of the light (VTK's light intensity; 1 = full).
    exponent : float
        Spot falloff inside the cone: brightness times ``cos(angle to the axis) **
        exponent`` (VTK's spot exponent). 0, the default, is a uniform cone: the shadow
        techniques' lights, for which :func:`meshlab_vis.render.shadows.plain_light_code`
        replaces VTK's generic light code with exact, cheaper code. The material views'
        key light uses :data:`KEY_EXPONENT`; the two are kept apart so every image stays
        as it was drawn (see :meth:`uniform_cone`).
    fill : float
        Intensity of a fill light along the view drawn with this light in the material
        views (:func:`meshlab_vis.render.scene.make_lights`; 0 = none). Fills cast no
        shadow; the shadow techniques draw only the light itself.
    """

    kind: str = "directional"
    position: tuple = (1.0, 1.0, 1.0)
    focal_point: tuple = (0.0, 0.0, 0.0)
    cone_angle: float = 30.0
    radius: float = 0.0
    samples: int = 16
    intensity: float = 1.0
    exponent: float = 0.0
    fill: float = 0.0

    def __post_init__(self):
        if self.kind not in KINDS:
            raise OptionError(f"light kind must be one of {', '.join(KINDS)}; got {self.kind!r}")
        if self.kind == "spot" and not 0.0 < self.cone_angle < 90.0:
            raise OptionError(f"a spot light's cone angle must be in (0, 90) degrees, got {self.cone_angle}")
        if self.radius < 0 or (self.radius > 0 and self.kind == "directional"):
            raise OptionError("an area light (radius > 0) must be a spot or point light with radius >= 0")
        if int(self.samples) < 1:
            raise OptionError(f"an area light needs at least one sample, got {self.samples}")
        if self.intensity < 0 or self.exponent < 0 or self.fill < 0:
            raise OptionError("light intensity, spot exponent and fill must be >= 0")
        if self.kind != "point":
            unit_vector(np.subtract(self.position, self.focal_point))

    @property
    def direction(self) -> np.ndarray:
        """Unit vector from the focal point towards the light, (3,)."""
        return unit_vector(np.subtract(self.position, self.focal_point))

    def to_light(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Directions from points to the light and the distance along them.

        Parameters
        ----------
        points : (k, 3) float

        Returns
        -------
        dirs : (k, 3) float, unit
        dist : (k,) float, inf for a directional light
        """
        if self.kind == "directional":
            dirs = np.broadcast_to(self.direction, points.shape).copy()
            return dirs, np.full(points.shape[0], np.inf)
        d = np.asarray(self.position, float) - points
        dist = np.linalg.norm(d, axis=1)
        return d / dist[:, None], dist

    def disk_samples(self, n: int, *, seed: int = 0) -> np.ndarray:
        """``n`` points spread over the light's disk as seen from its focal point, (n, 3).

        A spherical light looks like a disk of the same radius from afar; the points are a
        Fibonacci spiral (even area density) rotated by a seeded angle.
        """
        axis = self.direction
        a, b = perpendicular_frame(axis[None])
        u, v = -a[0], -b[0]  # the spiral's frame: that frame turned half about the axis
        k = np.arange(n) + 0.5
        r = self.radius * np.sqrt(k / n)
        phi = k * np.pi * (3.0 - np.sqrt(5.0)) + np.random.default_rng(seed).uniform(0, 2 * np.pi)
        return np.asarray(self.position, float) + r[:, None] * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)

    def uniform_cone(self, radius: float | None = None) -> "Light":
        """This light as the shadow techniques draw a view's key light: the same placement
        and cone with a uniform cone (``exponent`` 0) and, given ``radius``, that area.

        A material view's key light keeps VTK's cosine falloff when drawn without a shadow
        technique (:func:`meshlab_vis.render.offscreen.render_view`) and is a uniform cone
        when a technique draws it (there and in the viewer), as the images were drawn.
        """
        return replace(self, exponent=0.0, radius=self.radius if radius is None else float(radius))


def key_light(position, focal_point, cone_angle: float = 30.0, *, intensity: float = 1.0,
              fill: float = KEY_FILL) -> Light:
    """The key light of a material view: a spot light at ``position`` aimed at
    ``focal_point`` with VTK's cosine falloff (:data:`KEY_EXPONENT`) and a camera fill of
    intensity ``fill`` (:data:`KEY_FILL`; 0 = none).

    Parameters
    ----------
    position, focal_point : (3,) float, world units
    cone_angle : float, degrees
        Half-angle of the cone, in (0, 90).
    """
    return Light("spot", tuple(position), tuple(focal_point), cone_angle=cone_angle, intensity=intensity,
                 exponent=KEY_EXPONENT, fill=fill)