"""Layered hard cases for the baker: surfaces hidden behind, inside or under others.

Real characters are layered: an eyeball sits in a socket behind the eyelids, a mouth
opens onto an interior whose walls face inwards, cloth lies a hair's breadth over the
body. A LOD of such a model runs over every layer at once, and "the surface nearest to
the LOD" is often an inner one (its back, or a wall no viewer sees). Each builder
returns a closed-form-made Mesh at a sensible default size; ``subdivisions`` is the
icosphere level of the largest part (each level quadruples the faces).

:class:`NestedShells` is the analytic case: a displaced sphere over an inner shell at
0.9 R, with a thin smooth sheet over its top; the outer surface (what a viewer sees)
has its normal in closed form (:meth:`NestedShells.outer_normal`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from data_gen.analytic import _icosphere
from meshlab_vis.mesh import Mesh, as_mesh


def _join(parts: list[tuple[np.ndarray, np.ndarray]]) -> Mesh:
    """One mesh of several (V, F) parts (components stay separate)."""
    V, F, base = [], [], 0
    for v, f in parts:
        V.append(v)
        F.append(f + base)
        base += v.shape[0]
    return as_mesh(np.concatenate(V), np.concatenate(F))


def _keep_faces(V: np.ndarray, F: np.ndarray, keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The faces ``keep`` (m,) bool of (V, F), unused vertices dropped."""
    F = F[keep]
    used, inverse = np.unique(F, return_inverse=True)
    return V[used], inverse.reshape(F.shape)


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


@dataclass(frozen=True)
class NestedShells:
    """A displaced sphere r(d) = R (1 + a sin(f dx) sin(f dy) sin(f dz)) over an inner
    sphere of radius ``inner`` R, with a smooth spherical sheet (open, facing out) of
    radius R (1 + a + gap) over the directions within ``sheet_angle`` degrees of +z.

    Seen from outside, the sheet hides the bumps below it and the displaced sphere
    hides the inner shell: :meth:`outer_normal` is that surface's normal."""

    radius: float = 1.0
    amplitude: float = 0.05
    frequency: float = 6.0
    inner: float = 0.9
    gap: float = 0.02
    sheet_angle: float = 40.0

    def _r_grad(self, d: np.ndarray):
        s, c = np.sin(self.frequency * d), np.cos(self.frequency * d)
        r = self.radius * (1.0 + self.amplitude * s[:, 0] * s[:, 1] * s[:, 2])
        grad = self.radius * self.amplitude * self.frequency * np.column_stack(
            [c[:, 0] * s[:, 1] * s[:, 2], s[:, 0] * c[:, 1] * s[:, 2], s[:, 0] * s[:, 1] * c[:, 2]])
        return r, grad

    @property
    def sheet_radius(self) -> float:
        return self.radius * (1.0 + self.amplitude + self.gap)

    def under_sheet(self, d: np.ndarray) -> np.ndarray:
        """Whether the unit directions d (k, 3) lie under the sheet, (k,) bool."""
        return d[:, 2] > np.cos(np.radians(self.sheet_angle))

    def outer_normal(self, points: np.ndarray) -> np.ndarray:
        """The unit normal (k, 3) of the outer surface in the radial direction of each
        point (k, 3): the sheet's (radial) under it, the displaced sphere's elsewhere
        (normalize(r d - (I - d d^T) grad r))."""
        d = points / np.linalg.norm(points, axis=1, keepdims=True)
        r, grad = self._r_grad(d)
        n = r[:, None] * d - (grad - np.sum(grad * d, axis=1, keepdims=True) * d)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        return np.where(self.under_sheet(d)[:, None], d, n)

    def mesh(self, subdivisions: int = 6) -> Mesh:
        """The three layers: the displaced sphere at ``subdivisions``, the inner shell
        and the sheet one level coarser (81920 + 20480 + about 3000 faces at 6)."""
        d, F = _icosphere(subdivisions)
        outer = (self._r_grad(d)[0][:, None] * d, F)
        di, Fi = _icosphere(max(subdivisions - 1, 1))
        inner = (self.inner * self.radius * di, Fi)
        cap = self.under_sheet(di)[Fi].all(axis=1)
        sheet = _keep_faces(self.sheet_radius * di, Fi, cap)
        return _join([outer, inner, sheet])


def nested_shells(subdivisions: int = 6) -> Mesh:
    """:class:`NestedShells` with its default shape (about 105k faces at 6)."""
    return NestedShells().mesh(subdivisions)


def eyeball_socket(subdivisions: int = 6) -> Mesh:
    """A head (unit sphere) with an eye socket: the skin opens over the directions
    within 24 degrees of +z and dips into the socket around the opening (to 0.9 at the
    rim, a lid that turns inwards); an eyeball (sphere of radius 0.4, one level
    coarser) sits in the socket, its front at 0.985, most of it inside the head, where
    its back and sides face the head's inside. About 100k faces at 6."""
    d, F = _icosphere(subdivisions)
    angle = np.degrees(np.arccos(np.clip(d[:, 2], -1.0, 1.0)))
    hole, lid = 24.0, 14.0  # the opening and the width of the lid around it, degrees
    dip = 0.1 * (1.0 - _smoothstep((angle - hole) / lid))
    skin = _keep_faces((1.0 - dip)[:, None] * d, F, (angle[F] > hole).all(axis=1))
    de, Fe = _icosphere(max(subdivisions - 1, 1))
    r_eye = 0.4
    eye = (r_eye * de + [0.0, 0.0, 0.985 - r_eye], Fe)
    return _join([skin, eye])


def mouth_interior(subdivisions: int = 6) -> Mesh:
    """A head (unit sphere) with a mouth: a slit opening (60 by 12 degrees) below the
    front, and behind it the mouth's interior, an ellipsoidal bag whose walls face
    inwards (as a viewer looking into the mouth sees them), reaching to 0.015 under
    the skin above and below the slit (thin lips). About 100k faces at 6."""
    d, F = _icosphere(subdivisions)
    front = np.array([0.0, -0.3, 0.954])
    front /= np.linalg.norm(front)
    side = np.array([1.0, 0.0, 0.0])
    up = np.cross(front, side)
    a = np.degrees(np.arctan2(d @ side, d @ front))
    b = np.degrees(np.arctan2(d @ up, d @ front))
    slit = (np.abs(a) < 30.0) & (np.abs(b) < 6.0) & (d @ front > 0)
    skin = _keep_faces(d, F, ~slit[F].any(axis=1))
    dm, Fm = _icosphere(max(subdivisions - 1, 1))
    # The bag: an ellipsoid behind the slit, reaching just under the skin; the part
    # outside the head is cut away (the opening), the rest faces inwards.
    axes = np.array([0.55, 0.14, 0.3])  # along side, up, front
    centre = 0.82 * front
    local = dm * axes
    P = centre + local[:, 0:1] * side + local[:, 1:2] * up + local[:, 2:3] * front
    # Thin lips: the bag's top and bottom reach 0.015 under the skin.
    P *= np.minimum(1.0, 0.985 / np.linalg.norm(P, axis=1))[:, None]
    inside = (np.linalg.norm(P, axis=1) < 0.999)[Fm].all(axis=1)
    opening = (P @ front > 0.93)[Fm].all(axis=1) & ((np.abs(dm[:, 1]) < 0.45)[Fm].all(axis=1))
    bag = _keep_faces(P, Fm[:, ::-1], inside & ~opening)
    return _join([skin, bag])


def sheet_over_body(subdivisions: int = 6) -> Mesh:
    """A body (unit sphere with gentle bumps) and a cloth draped over its top: a thin
    sheet (thickness 0.006, its outer side facing out and its inner side facing the
    body) 0.02 over the body within 60 degrees of +z, with folds of 0.008 amplitude
    running around the body; the cloth's hem hangs free. About 115k faces at 6."""
    d, F = _icosphere(subdivisions)
    bumps = 1.0 + 0.01 * np.sin(9 * d[:, 0]) * np.sin(9 * d[:, 1])
    body = (bumps[:, None] * d, F)
    dc, Fc = _icosphere(max(subdivisions - 1, 1))
    cover = (np.degrees(np.arccos(np.clip(dc[:, 2], -1.0, 1.0))) < 60.0)[Fc].all(axis=1)
    phi = np.arctan2(dc[:, 1], dc[:, 0])
    lift = 1.0 + 0.01 * np.sin(9 * dc[:, 0]) * np.sin(9 * dc[:, 1]) + 0.02 + 0.008 * np.sin(12 * phi)
    t = 0.003
    outer = _keep_faces((lift + t)[:, None] * dc, Fc, cover)
    inner = _keep_faces((lift - t)[:, None] * dc, Fc[:, ::-1], cover)
    return _join([body, outer, inner])
