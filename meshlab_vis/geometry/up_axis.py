"""A model's up axis: from its file's conventions, or from its shape.

Every view of a model (the demo's, the atlas pictures', the viewer's) stands its camera
and key light on the model's up axis (``render.scene.framing``), so a Z-up model is not
shown lying on its back or from below. The axis is found in this order
(:func:`detect_up`):

1. the format's own rule (``defaults.UP.by_suffix``): glTF 2.0 is +Y up by its
   specification; STL is +Z up by the convention of 3D printing and CAD (the build
   direction of every slicer); OBJ is +Y up (the default of the common exporters);
2. the program named in the file's header (``defaults.UP.by_generator``): a PLY written by
   Blender keeps Blender's +Z up;
3. the model's shape (:func:`up_from_shape`): the axis along which the model has a clear
   flat base, i.e. the most surface facing down within a thin slab above its lowest
   point (a statue's plinth, a character's soles, the bottom of a vase);
4. otherwise +Y (``defaults.UP.fallback``), the most common convention.

Only positive axes are told apart (``x``, ``y``, ``z``); the command line's ``--up``
overrides all of this.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import UP
from meshlab_vis.errors import OptionError
from meshlab_vis.mesh import bounds, face_areas

#: The axes a model can stand on, in index order.
AXES = ("x", "y", "z")


@dataclass(frozen=True)
class UpAxis:
    """A model's up axis and why it is that one.

    Attributes
    ----------
    axis : "x", "y" or "z"
    reason : str
        Shown to the user, e.g. ``"STL files are Z-up by convention"``.
    """

    axis: str
    reason: str


def check_up(axis: str) -> str:
    """``axis`` if it is one of :data:`AXES`; :class:`OptionError` otherwise."""
    if axis not in AXES:
        raise OptionError(f"--up {axis!r}: use x, y or z")
    return axis


def axis_frame(axis: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The view frame of a model standing on ``axis``: right, up and front unit vectors
    (each (3,), right-handed: right x up = front).

    For +Y up it is (+x, +y, +z), the camera convention of glTF and OpenGL; for +Z up
    (+x, +z, -y), the front view of Z-up tools (looking along +y); for +X up (+z, +x, +y),
    the cyclic turn of the Y-up frame.
    """
    frames = {"y": ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
              "z": ((1, 0, 0), (0, 0, 1), (0, -1, 0)),
              "x": ((0, 0, 1), (1, 0, 0), (0, 1, 0))}
    right, up, front = (np.array(v, dtype=np.float64) for v in frames[check_up(axis)])
    return right, up, front


def base_scores(V: np.ndarray, F: np.ndarray, *, slab: float = UP.base_slab,
                angle: float = UP.base_angle) -> np.ndarray:
    """Per axis, the fraction of the surface area that forms a base on it, (3,) float.

    A face belongs to the base of axis ``k`` when its centroid lies within ``slab`` times
    the model's extent along ``k`` above the lowest point and its normal is within
    ``angle`` degrees of ``-k`` (it faces down). Meshes above ``UP.max_faces`` faces
    are scored on an evenly strided subset (area fractions are kept).
    """
    if F.shape[0] > UP.max_faces:
        F = F[:: -(-F.shape[0] // UP.max_faces)]
    P = V[F]  # (m, 3, 3)
    normal = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    area = face_areas(V, F)
    total = float(area.sum())
    if not total > 0:
        return np.zeros(3)
    centroid = P.mean(axis=1)
    lo, hi = bounds(V)
    extent = hi - lo
    cos = np.cos(np.radians(angle))
    scores = np.zeros(3)
    for k in range(3):  # three axes, each one vectorized pass over the faces
        down = -normal[:, k] >= cos * 2.0 * area  # |normal| = twice the area
        low = centroid[:, k] - lo[k] <= slab * extent[k]
        scores[k] = float(area[down & low].sum()) / total
    return scores


def up_from_shape(V: np.ndarray, F: np.ndarray) -> UpAxis | None:
    """The axis on which the model has a clear base (:func:`base_scores`), or None.

    Clear: the largest base holds at least ``UP.base_min_area`` of the surface and at
    least ``UP.base_ratio`` times the next largest.
    """
    scores = base_scores(V, F)
    order = np.argsort(scores)[::-1]
    best, second = scores[order[0]], scores[order[1]]
    if best < UP.base_min_area or best < UP.base_ratio * second:
        return None
    axis = AXES[int(order[0])]
    return UpAxis(axis, f"its flat base faces -{axis} ({100 * best:.1f}% of the surface)")


def up_from_file(path: Path | str | None) -> UpAxis | None:
    """The up axis the file's format or the program that wrote it implies, or None."""
    if path is None:
        return None
    path = Path(path)
    suffix = path.suffix.lower()
    for known, axis in UP.by_suffix:
        if suffix == known:
            return UpAxis(axis, f"{suffix.lstrip('.').upper()} files are {axis.upper()}-up by convention")
    rules = [(word, axis) for s, word, axis in UP.by_generator if s == suffix]
    if rules:
        try:
            with open(path, "rb") as fh:
                head = fh.read(UP.header_bytes).lower()
        except OSError:
            return None
        for word, axis in rules:
            if word.encode() in head:
                return UpAxis(axis, f"written by {word.capitalize()}, which is {axis.upper()}-up")
    return None


def detect_up(path: Path | str | None, V: np.ndarray, F: np.ndarray, *, given: str | None = None) -> UpAxis:
    """The up axis of the model ``V``, ``F`` read from ``path``: ``given`` (the command
    line's ``--up``) if set, else the file's convention, else its shape, else
    ``UP.fallback`` (see the module's docstring)."""
    if given is not None:
        return UpAxis(check_up(given), "given with --up")
    found = up_from_file(path) or up_from_shape(V, F)
    if found is not None:
        return found
    return UpAxis(UP.fallback, f"no convention or clear base: {UP.fallback.upper()}-up, the common default")
