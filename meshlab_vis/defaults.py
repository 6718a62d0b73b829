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
    #: Input faces above which a vertex-clustering pass runs before quadric collapse.
    staged_above: int = 400_000
    #: Target face count of the clustering pass (quadric collapse then finishes).
    staged_target: int = 60_000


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


@dataclass(frozen=True)
class ShadowDefaults:
    #: Shadow map side, texels, and the accepted range.
    resolution: int = 2048
    min_resolution: int = 64
    max_resolution: int = 4096
    kernel: str = "5x5"
    #: Poisson-disk radius, texels (box kernels use a spacing of 1 texel).
    poisson_radius: float = 2.5
    #: Constant depth bias, world units (the scenes are about 2 units across).
    bias_constant: float = 0.002
    #: Slope-scaled bias, multiples of the receiver's depth change per texel.
    bias_slope: float = 1.0
    receiver_plane: bool = True
    #: Largest PCSS blocker-search and filter radius, texels.
    pcss_max_radius: float = 48.0
    #: Multi-sample area light: point lights over the light's disk, and their map size.
    area_samples: int = 16
    max_area_samples: int = 24
    area_resolution: int = 1024
    #: Radius of the sweep scene's spherical area light, world units.
    area_radius: float = 0.2
    #: Ambient share of the shading (the rest is diffuse).
    ambient: float = 0.25
    #: Monte Carlo rays per pixel of the area-light reference (stratified).
    mc_samples: int = 400
    #: Half-width of the band around shadow edges, pixels.
    edge_band: int = 3
    #: Image size of the report's renders, pixels.
    view_size: int = 512
    out: str = "out/shadows"


SHADOWS = ShadowDefaults()
