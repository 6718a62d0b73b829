"""The pipeline's options: one type for every entry point, one validation.

``demo``, ``bake``, the viewer and batch runs all build an :class:`Options`; each stage
reads the fields it depends on (:data:`~meshlab_vis.pipeline.stages.STAGES` names them),
and :meth:`Options.validate` checks them all before any stage runs, with the checks the
stages' own functions make (atlas, bake resolution, samples), so a message reads the
same whichever entry point the value came through.
"""

from __future__ import annotations

from dataclasses import dataclass

from meshlab_vis.bake.maps import check_resolution, check_rule
from meshlab_vis.bake.raster import sample_offsets
from meshlab_vis.defaults import BAKE_RULE, DEMO, MAX_VIEW_SIZE, MIN_VIEW_SIZE
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.atlas import check_atlas_options
from meshlab_vis.geometry.simplify import check_faces
from meshlab_vis.geometry.up_axis import check_up
from meshlab_vis.mesh import Mesh
from meshlab_vis.render.light import Light


@dataclass(frozen=True)
class Options:
    """How the chain runs (defaults from ``defaults.DEMO``).

    Attributes
    ----------
    faces : int
        LOD face count (simplify).
    method : str
        Atlas method, ``"auto"`` or one of ``geometry.atlas.ATLAS_METHODS``.
    res, gutter : int
        Map size and the texels between charts (atlas, bake).
    samples : int
        Samples per texel, a square number (bake).
    cage : float or None
        Ray distance of the bake in model units; None: from the Hausdorff distance.
    ao_rays : int
        Ambient-occlusion rays per sample (0: no AO map).
    light : Light or None
        Light of the light map (None: no light map).
    object_space : bool
        Also bake the object-space normal map.
    bake_rule : str
        Which high-res surface a texel shows, ``"cage"`` or ``"nearest"`` (bake;
        ``bake.maps``).
    basecolor : bool
        Also bake the base-colour map (from the input's textures and vertex colours);
        the render stage then draws the colour views.
    view_size, frame_repeats, shadows, multi_samples
        The rendered views: pixels per side, most timed frames, shadow pass, MSAA.
    up : "x", "y" or "z"
        The input's up axis, on which the views stand their camera and key light
        (``geometry.up_axis.detect_up`` finds it).
    """

    faces: int = DEMO.faces
    method: str = "auto"
    res: int = DEMO.res
    samples: int = DEMO.samples
    gutter: int = DEMO.gutter
    cage: float | None = None
    ao_rays: int = 0
    light: Light | None = None
    object_space: bool = False
    basecolor: bool = False
    view_size: int = DEMO.view_size
    frame_repeats: int = DEMO.frame_repeats
    shadows: bool = True
    multi_samples: int = DEMO.multi_samples
    up: str = "y"
    bake_rule: str = BAKE_RULE.rule

    def validate(self, high: Mesh | None = None) -> None:
        """Raise :class:`OptionError` naming the first bad value (``faces`` against
        ``high``'s face count when it is given: the chain simplifies ``high``)."""
        check_resolution(self.res, self.samples)
        check_rule(self.bake_rule)
        sample_offsets(self.samples)
        if not 1 <= self.gutter <= self.res // 8:
            raise OptionError(f"--gutter {self.gutter}: use 1 to {self.res // 8} texels at --res {self.res}")
        check_atlas_options(self.method, self.res, self.gutter)
        if high is not None:
            check_faces(self.faces, high.n_faces)
        if not MIN_VIEW_SIZE <= self.view_size <= MAX_VIEW_SIZE:
            raise OptionError(f"--size {self.view_size}: use a view size between {MIN_VIEW_SIZE} and "
                              f"{MAX_VIEW_SIZE} pixels")
        if self.frame_repeats < 1:
            raise OptionError("--frames must be at least 1")
        check_up(self.up)
        if self.cage is not None and not (self.cage > 0 and self.cage < float("inf")):
            raise OptionError(f"--cage {self.cage}: give a positive distance in model units")

    def report(self) -> dict:
        """The options a report records (JSON-ready)."""
        return {"faces": self.faces, "res": self.res, "samples": self.samples, "view_size": self.view_size,
                "gutter": self.gutter, "shadows": self.shadows, "frame_repeats": self.frame_repeats,
                "multi_samples": self.multi_samples, "up": self.up, "bake_rule": self.bake_rule,
                "basecolor": self.basecolor}
