"""Every default in one place, tuned to work on the built-in model."""

from dataclasses import dataclass

#: Hard limits that protect the machine from absurd requests.
MAX_FACES = 50_000_000
MAX_FILE_BYTES = 4 * 1024**3
MAX_TEXTURE_RES = 16384
MIN_TEXTURE_RES = 16

#: Geometric tolerances (relative to the bounding-box diagonal unless noted).
DEGENERATE_AREA_REL = 1e-14


@dataclass(frozen=True)
class DemoDefaults:
    faces: int = 500
    res: int = 2048
    samples: int = 4
    view_size: int = 1024
    out: str = "out/demo"
    gutter: int = 4
    frame_repeats: int = 3


DEMO = DemoDefaults()


@dataclass(frozen=True)
class SimplifyDefaults:
    #: Input faces above which a fast quadric pre-pass runs before pymeshlab's QEC.
    staged_above: int = 400_000
    #: Target face count of the pre-pass (pymeshlab's QEC then finishes).
    staged_target: int = 50_000


SIMPLIFY = SimplifyDefaults()


@dataclass(frozen=True)
class BakeDefaults:
    #: Cage distance as a multiple of the measured Hausdorff distance (low -> high).
    cage_factor: float = 1.5
    #: Minimum cage distance, relative to the bounding-box diagonal.
    cage_min_rel: float = 0.002
    #: Fraction of rays that may miss before baking is refused as "meshes do not overlap".
    max_miss_fraction: float = 0.5
    dilate_texels: int = 2


BAKE = BakeDefaults()
