"""Every default in one place, tuned to work on the built-in model."""

from dataclasses import dataclass

#: Hard limits that protect the machine from absurd requests.
MAX_FACES = 50_000_000
MAX_FILE_BYTES = 4 * 1024**3
MAX_TEXTURE_RES = 16384
MIN_TEXTURE_RES = 16
#: Rendered views, pixels per side.
MIN_VIEW_SIZE = 64
MAX_VIEW_SIZE = 8192

#: Geometric tolerances (relative to the bounding-box diagonal unless noted).
DEGENERATE_AREA_REL = 1e-14


@dataclass(frozen=True)
class DemoDefaults:
    faces: int = 500
    res: int = 2048
    samples: int = 4
    view_size: int = 1024
    gutter: int = 4
    #: Most timed frames per view (the median is kept); timing stops once
    #: ``frame_budget_s`` seconds are spent: a 500-triangle view times all of them, the
    #: 3.6M-triangle original one (about 0.9 s on llvmpipe; a frame that long varies
    #: little, and a second one would add its time to the demo's).
    frame_repeats: int = 10
    frame_budget_s: float = 0.5
    #: Nice value of the thread that draws the original's view beside the chain (and of
    #: the rasterizer threads it starts): the chain's stages come first on the cores.
    background_nice: int = 10
    #: MSAA samples per pixel of the demo's views (the same for all three). Off: on
    #: llvmpipe 4x MSAA doubles the 3.6M-triangle view's frame time, and FLIP is the same.
    multi_samples: int = 0
    #: The demo's goals: FLIP of the mapped view at most this fraction of the plain
    #: LOD's (both against the original), and its frame at most this fraction of the
    #: original's frame time.
    goal_flip_ratio: float = 0.6
    goal_frame_time_ratio: float = 0.05


DEMO = DemoDefaults()


@dataclass(frozen=True)
class FramingDefaults:
    """Where the comparison views' camera and key light stand (``render.scene.framing``)."""

    #: Camera direction about the model's up axis (y) and above the horizon, degrees:
    #: a three-quarter view that shows two sides and the top.
    azimuth: float = 30.0
    elevation: float = 15.0
    #: Full vertical field of view, degrees.
    view_angle: float = 30.0
    #: Free border on each side of a view, as a fraction of its width and height: the
    #: camera stands where every corner of the model's bounding box lies inside it.
    margin: float = 0.05
    #: Key light relative to the camera, degrees: from the upper left, so shading and
    #: the shadow on the ground both show.
    light_azimuth: float = -40.0
    light_elevation: float = 50.0
    #: The key light stands this many bounding radii from the centre; its cone covers
    #: the bounding sphere with this margin.
    light_distance: float = 4.0
    cone_margin: float = 1.25
    #: Intensity of the camera fill light beside the key light (what the key misses is
    #: not black) and the key light's spot falloff (VTK's cosine falloff inside the cone).
    key_fill: float = 0.3
    key_exponent: float = 1.0


FRAMING = FramingDefaults()


@dataclass(frozen=True)
class OutputDefaults:
    """Each command's output directory (``--out``)."""

    demo: str = "out/demo"
    bake: str = "out/bake"
    atlas: str = "out/atlas"
    shadows: str = "out/shadows"
    gallery: str = "out/gallery"


OUT = OutputDefaults()


@dataclass(frozen=True)
class SimplifyDefaults:
    #: Input faces above which a pre-pass (meshoptimizer) makes an intermediate mesh
    #: that the candidate simplifiers start from (QEC costs ~40 us per input face, and
    #: three candidates run: on 225k faces unstaged they took 6x the staged path).
    staged_above: int = 100_000
    #: The intermediate mesh's faces: at least ``staged_target``, and
    #: ``intermediate_per_face`` per target face (20k for 500: the candidates there take
    #: under a second; 50k measured no closer on the default model).
    staged_target: int = 20_000
    intermediate_per_face: int = 40
    #: The pre-pass first clusters vertices down to this many faces (0.3 s on 3.6M; a
    #: grid cell about 1/600 of the model).
    sloppy_target: int = 400_000
    #: A dense vertex this many times farther from the LOD than the mean marks a
    #: collapsed part; its QEC weight is 1 + (d / mean)^2, at most ``max_weight``.
    collapse_ratio: float = 8.0
    max_weight: float = 1000.0
    #: Dense vertices (subsampled) and, on the staged path, LOD samples of the
    #: candidates' Hausdorff estimate (unstaged: as many as ``DISTANCE.low_samples``).
    reference_points: int = 20_000
    reference_low_samples: int = 8_000
    #: How many of the closest candidates get their vertices fitted, and in how many
    #: project-and-solve rounds.
    fitted_candidates: int = 3
    fit_iterations: int = 3
    #: The LOD kept is at least as close as every single pass where a candidate is: its
    #: mean no larger than theirs, its max within this factor of theirs.
    max_tolerance: float = 1.05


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
    #: Ambient-occlusion ray length, relative to the bounding-box diagonal.
    ao_distance_rel: float = 0.1
    ao_rays: int = 32


BAKE = BakeDefaults()


@dataclass(frozen=True)
class AtlasDefaults:
    #: Target texture resolution (texels per side) and gap between charts in texels.
    resolution: int = 1024
    gutter: int = 4
    #: A chart whose own normalized L2 stretch exceeds this is split (method "auto").
    max_chart_stretch: float = 1.015
    #: Weight of the normal deviation (1 - cos) against distance when growing charts:
    #: high values put seams on creases.
    crease_weight: float = 8.0
    #: Lloyd iterations that move chart seeds to chart centers.
    lloyd_iterations: int = 4
    #: Rounds of border smoothing after segmenting and splitting (a face poking into
    #: another chart joins it): straighter outlines pack tighter.
    smoothing: int = 10
    #: Seeds of the segmentation for a surface whose normals cover the whole sphere (a
    #: closed one); fewer as the normals agree more (one for a flat patch). Charts that
    #: fail the checks are split afterwards, so this only sets the starting point.
    initial_charts: int = 8
    #: Most splits of failing charts before giving up (each split adds one chart).
    max_splits: int = 100_000
    #: SLIM iterations (symmetric Dirichlet) after the start map.
    slim_iterations: int = 4
    #: Method "auto" refines with SLIM only charts whose LSCM map stretches at most this
    #: much (L2); others are split right away (SLIM seldom brings them under the bound).
    slim_max_start: float = 1.5
    #: SLIM runs one iteration at a time: a chart that still stretches more than this
    #: (L2) after an iteration is split instead of iterated on (later iterations lower
    #: the stretch far less than the first; about 1 + 2 (max_chart_stretch - 1)).
    slim_give_up: float = 1.03
    #: Charts of at most this many vertices get their LSCM maps from one block-diagonal
    #: solve per round (libigl's per-call cost exceeds such a solve); larger ones from
    #: libigl one by one (it factors big systems faster than SuperLU).
    lscm_batch_vertices: int = 2000
    #: Charts of at most this many vertices get theirs from a dense solve each (in one
    #: compiled pass): cheaper than assembling and factoring a sparse system that small.
    lscm_dense_vertices: int = 64
    #: Inverse-iteration steps of the spectral (free-boundary) conformal map.
    spectral_iterations: int = 30
    #: Rotations tried per chart when packing (evenly spaced over 360 degrees after
    #: aligning its minimum-area rectangle; a multiple of 4: quarter turns are exact).
    pack_rotations: int = 4
    #: Cells per side of the grid on which packing searches positions (a cell is
    #: ceil(resolution / pack_grid) texels); charts then slide texel by texel.
    pack_grid: int = 256
    #: Most charts split while packing because they fit nowhere (each split keeps the
    #: unfolding, so stretch is unchanged; it adds a seam and a chart).
    pack_splits: int = 64
    #: Relative precision of the search for the largest texel density that fits.
    pack_precision: float = 0.015
    #: Utilization (chart area over atlas area) at which the first packing that fits is
    #: kept: the search for a denser one stops there (each try packs every chart again).
    #: The search for the density starts there too (a typical utilization).
    pack_enough: float = 0.77
    #: A UV triangle with signed area below this fraction of the mean is a fold.
    fold_area_rel: float = 1e-12
    #: Regions MeshLab's Voronoi atlas starts from (method "pymeshlab-voronoi").
    voronoi_regions: int = 10


ATLAS = AtlasDefaults()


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


SHADOWS = ShadowDefaults()


@dataclass(frozen=True)
class ViewerDefaults:
    #: Pipeline panel start values: the demo's (the viewer shows what ``make demo``
    #: measures; its stage results come from the disk cache after the first run).
    faces: int = DEMO.faces
    res: int = DEMO.res
    samples: int = DEMO.samples
    #: Results kept per pipeline stage in memory (a 2048 px bake holds a few hundred MB),
    #: and on disk per stage and for loaded meshes (between runs of the viewer).
    cache_per_stage: int = 3
    disk_cache_per_stage: int = 4
    #: Render view size the benchmark and the frame-time goal use, pixels.
    view_width: int = 800
    view_height: int = 600
    #: Window size on first start (later starts restore the last one).
    window_width: int = 1600
    window_height: int = 820
    #: MSAA samples of the interactive views (0: off; llvmpipe pays for every sample).
    multi_samples: int = 0
    #: Views other than the one being dragged redraw this long after the camera stops
    #: (milliseconds), so a slow full-resolution view never stalls the LOD views.
    linked_redraw_ms: int = 250
    #: Sliders apply this long after the last change (milliseconds).
    slider_delay_ms: int = 120
    #: Side of the light-depth inset, pixels.
    depth_inset: int = 192
    #: Entries of File > Open Recent.
    recent_files: int = 8
    #: Largest side of the UV-layout and map images shown, pixels.
    map_preview: int = 512
    #: Pipeline panel ranges. Faces: from 4, the smallest closed LOD (``check_faces``), to
    #: a million (more than an interactive LOD needs), in steps of 100 (a fifth of the
    #: 500-face start). Map resolutions: powers of two, 64 to
    #: 4096 texels. Bake samples: the square sample grids of the bake (1, 2x2, 3x3, 4x4
    #: per texel). Gutter: 1 texel (charts never touch) to 64.
    faces_range: tuple = (4, 1_000_000)
    faces_step: int = 100
    map_resolutions: tuple = (64, 128, 256, 512, 1024, 2048, 4096)
    bake_samples: tuple = (1, 4, 9, 16)
    gutter_range: tuple = (1, 64)
    #: Views shown on first start (later starts restore the last choice): all three, the
    #: comparison the viewer is for.
    views: int = 3
    #: Views with more triangles than this redraw only once the linked camera rests: the
    #: default model's 3.6M-triangle original takes 0.5-0.7 s a frame on llvmpipe, and a
    #: drag must redraw the LOD views at 10 fps or more.
    cheap_triangles: int = 200_000
    #: Sliders, each (start, lowest, highest, step). Light direction, degrees: azimuth
    #: relative to the camera, starting where ``render.scene.framing`` puts the batch
    #: report's key light, and elevation above the ground, kept above the ground plane
    #: that receives the shadow and short of straight overhead.
    light_azimuth: tuple = (int(FRAMING.light_azimuth), -180, 180, 1)
    light_elevation: tuple = (int(FRAMING.light_elevation), 5, 89, 1)
    #: Normal-map strength: 1, the baked normals as they are, up to 2, the relief doubled.
    normal_map_strength: tuple = (1.0, 0.0, 2.0, 0.05)
    #: Constant shadow bias, thousandths of the bounding-box diagonal: the library's
    #: ``SHADOWS.bias_constant`` (0.002 world units on scenes about 2 units across), up
    #: to five times that. The slope-scaled bias: the library's, up to four times that.
    shadow_bias: tuple = (2.0, 0.0, 10.0, 0.1)
    slope_bias: tuple = (SHADOWS.bias_slope, 0.0, 4.0 * SHADOWS.bias_slope, 0.1)
    #: PCF kernel radius, texels: 1 is the box kernels' own tap spacing (their 2x2-gather
    #: lookup needs exactly 1), up to 6 for wide soft edges.
    pcf_radius: tuple = (1.0, 0.5, 6.0, 0.25)
    #: Light radius of PCSS and the area light, percent of the bounding-box diagonal: a
    #: light a twentieth of the model's size softens the far ends of the shadows and
    #: keeps contact shadows sharp.
    light_size: tuple = (5.0, 0.5, 25.0, 0.5)
    #: Shadow-map side on start, texels, and the choices offered (up to
    #: ``SHADOWS.max_resolution``): 1024 gives about one texel per pixel over an
    #: 800 x 600 view, and the views bake the map again whenever the light or a knob
    #: changes (the library's 2048 would cost four times as much per bake).
    shadow_resolution: int = 1024
    shadow_resolutions: tuple = (256, 512, 1024, 2048, 4096)
    #: Multi-sample area light: each light sample bakes and looks up its own map, so it
    #: starts at 4 samples (the slider goes to the library's most) of 512 texels, which
    #: keep a drag above 10 fps (``benchmarks/bench_viewer.py``); the batch comparison
    #: uses ``SHADOWS.area_samples`` of ``SHADOWS.area_resolution``.
    area_samples: tuple = (4, 1, SHADOWS.max_area_samples, 1)
    area_resolution: int = 512
    #: Status-bar messages, milliseconds: notices (busy, cancelled), results (a load, a
    #: run, an export, a report), errors (longest: they say what went wrong and why).
    notice_ms: int = 5000
    result_ms: int = 10_000
    error_ms: int = 15_000
    #: Closing the window waits this long for a cancelled job's thread to stop, ms.
    close_wait_ms: int = 10_000
    #: The key light's cone covers the ground's corners with this margin (the views frame
    #: the model with a margin and show the ground around it), up to this half-angle,
    #: degrees (a spot light's cone must stay below 90).
    ground_cone_margin: float = 1.05
    max_cone: float = 80.0


VIEWER = ViewerDefaults()


@dataclass(frozen=True)
class MaterialDefaults:
    #: The models' diffuse colour, linear RGB: every material's ``Surface`` and the
    #: exported LOD's MTL ``Kd`` and glTF ``baseColorFactor`` (a warm clay that shows
    #: shading detail better than white).
    surface_color: tuple = (0.82, 0.70, 0.55)
    #: Relief (parallax occlusion) linear steps at normal incidence and at grazing angles,
    #: bisection steps after them (before the final interpolation), and the self-shadow
    #: march's steps per relief depth (a march from the deepest point takes that many, from
    #: near the top one or two).
    relief_min_steps: int = 6
    relief_max_steps: int = 16
    relief_refine_steps: int = 2
    relief_shadow_steps: int = 6
    #: Depth difference (fraction of the relief depth) over which a relief shadow fades in.
    relief_shadow_softness: float = 0.05
    #: Anisotropic filtering of the material maps, most samples per lookup (1 = off; VTK's
    #: default is 4). Off: on llvmpipe a lookup into a map with 4x filtering costs about
    #: four lookups without (19 against 5 ms per lookup per 1024 x 1024 frame at 60 degrees
    #: from the normal), which alone puts parallax and height-field bump mapping over 2x
    #: Phong, and changes the gallery's parallax errors by at most 0.01 FLIP.
    anisotropy: float = 1.0
    #: Alpha-test threshold (texels with alpha below it are discarded).
    alpha_threshold: float = 0.5
    #: Displacement: world height = scale (h - midlevel) + bias.
    displacement_midlevel: float = 0.5
    #: Gallery: image side (full run, --quick), view angles from the normal, degrees.
    gallery_size: int = 512
    gallery_quick_size: int = 128
    view_angles: tuple = (0.0, 30.0, 60.0, 75.0)
    #: Gallery textures: side in texels, relief depth of the brick wall (world units on a
    #: plane 2 units across) and its tiling.
    texture_res: int = 256
    brick_depth: float = 0.08
    brick_tiles: int = 2
    #: Grid of the dense reference geometry (quads per side) for the full run and --quick.
    reference_grid: int = 384
    reference_quick_grid: int = 128


MATERIALS = MaterialDefaults()


# --------------------------------------------------------------------------- reading files
#: Largest coordinate magnitude a reader accepts. VTK and the GPU hold positions as
#: float32 (largest value 3.4e38) and square them (lengths, dot products), so the square
#: of a coordinate must fit: 1e18**2 = 1e36. In float64 (the library's own arithmetic) a
#: product of up to 17 such coordinates stays finite. Real models (millimetres to
#: kilometres, geographic coordinates) are many orders of magnitude below it.
MAX_COORDINATE = 1e18


@dataclass(frozen=True)
class UpDefaults:
    """How a model's up axis is found when ``--up`` is not given
    (``geometry.up_axis.detect_up``)."""

    #: File formats whose up axis is a rule: glTF 2.0 (+Y, its specification), STL (+Z,
    #: the build direction of 3D printing and CAD), OBJ (+Y, the common exporters'
    #: default).
    by_suffix: tuple = ((".gltf", "y"), (".glb", "y"), (".stl", "z"), (".obj", "y"))
    #: (suffix, word in the header, axis): a program named in a file's header whose
    #: files keep its up axis. Blender's PLY exporter keeps its +Z up.
    by_generator: tuple = ((".ply", "blender", "z"),)
    #: Bytes of the file's start searched for those words (a PLY header is text).
    header_bytes: int = 4096
    #: The shape heuristic: a face is part of the base on an axis when its centroid lies
    #: within this fraction of the model's extent above the lowest point and it faces
    #: down within this angle (degrees). A base is clear when it holds at least
    #: ``base_min_area`` of the surface and ``base_ratio`` times any other axis's: the
    #: Stanford bunny's base on +Y is 4.9% of its surface, 13x the next axis's, a T-pose
    #: figure's soles 3.6x its chest's; a cube's three are equal and pymeshlab's femur
    #: (1.6x) is too close to call: +Y then.
    base_slab: float = 0.01
    base_angle: float = 30.0
    base_min_area: float = 0.005
    base_ratio: float = 2.0
    #: Faces scored at most (a strided subset above: a fraction of areas needs no more).
    max_faces: int = 500_000
    #: No convention and no clear base: +Y, the most common convention.
    fallback: str = "y"


UP = UpDefaults()


@dataclass(frozen=True)
class BatchDefaults:
    """``meshlab-vis batch``: parameter sweeps on Dask (``pipeline/batch.py``)."""

    #: The spec's grid where it leaves a key out: the demo's LOD and map, and 512-pixel
    #: views (a sweep renders every view of every run; 1024 costs 4x the render time).
    faces: tuple = (DEMO.faces,)
    res: tuple = (1024,)
    samples: tuple = (DEMO.samples,)
    view_size: int = 512
    #: Memory limit per worker process ("auto": the machine's memory over the worker
    #: count, Dask's own rule). A worker above 95% of it is restarted and its run retried.
    memory_limit: str = "auto"
    #: Largest grid a spec may ask for (a typo such as faces = [500, 5000000] x 40 inputs
    #: should fail at once rather than queue days of work).
    max_runs: int = 10_000
    #: Thumbnail width of each run's comparison in ``report.html``, pixels.
    thumb_width: int = 360
    out: str = "out/batch"


BATCH = BatchDefaults()


@dataclass(frozen=True)
class DistanceDefaults:
    #: Dense meshes up to this many faces get an exact low -> high Hausdorff side (an AABB
    #: over them builds in well under a second); above it the nearest-vertex bound is used.
    exact_below: int = 500_000
    #: Dense vertices measured against the LOD, and points on the LOD measured against
    #: the dense mesh; the mean pools both sides in this proportion.
    samples: int = 200_000
    low_samples: int = 30_000


DISTANCE = DistanceDefaults()


@dataclass(frozen=True)
class BakeRuleDefaults:
    #: Which high-res surface a texel sample takes. "cage": the one a viewer sees from
    #: outside the LOD within the cage (a ray from the cage inwards, the first face
    #: turned towards it; back faces passed through): right on layered geometry (an eye
    #: in its socket, a mouth interior, cloth over a body), where the nearest surface is
    #: often an inner shell. "nearest": the surface nearest along +-N within the cage.
    #: Chosen by measurement (README, "Bake rule").
    rule: str = "cage"
    #: Rounds of neighbour averaging of the cage's vertex directions after the
    #: area-weighted normals. None: every round turns the rays further from the LOD's
    #: normals where a 500-face LOD bends sharply (inverted texels on pymeshlab's cow
    #: 0.016% at 0 rounds, 0.85% at 1, 1.4% at 2; fallback texels on its bunny 0.19%,
    #: 0.16%, 0.34%).
    cage_smoothing: int = 0


BAKE_RULE = BakeRuleDefaults()
#: The bake rules (``Options.bake_rule``, ``--bake-rule``).
BAKE_RULES = ("cage", "nearest")


@dataclass(frozen=True)
class AtlasDensityDefaults:
    #: Utilization (chart area over atlas area) an atlas should reach: where the
    #: packer's density search ends below it, more tries follow (geometry.packing).
    target: float = 0.75
    #: Utilizations above ``target`` of those tries, densest first (0: the target),
    #: on the search's position grid and on one of half its cell.
    levels: tuple = (0.01, 0.005, 0.0)
    #: Each such try starts again up to this many times with the chart that fitted
    #: nowhere moved ahead (only on atlases that end below the target).
    restarts: int = 8
    #: Where none fits, tries below the target this far apart (utilization), down to
    #: the density the search found.
    step_below: float = 0.01
    #: Where the first packing ends below ``target``, charts whose outline and gutter
    #: take more than this many texels per texel of their own area (at the density the
    #: packer starts from) are merged into the neighbour they share the most outline
    #: with, and packed again (the denser packing kept), where the union still passes the
    #: chart checks (geometry.atlas) and its minimum-area rectangle (grown by half the
    #: gutter) is at most ``merge_footprint`` times the two charts' together; up to
    #: ``merge_rounds`` rounds.
    merge_overhead: float = 0.07
    merge_rounds: int = 10
    merge_footprint: float = 1.15
    #: A merged chart may stretch up to this much (L2, its own) as long as the atlas's
    #: area-weighted L2 stays at most ``merge_l2``.
    merge_stretch: float = 1.03
    merge_l2: float = 1.012


ATLAS_DENSITY = AtlasDensityDefaults()


@dataclass(frozen=True)
class ColourDefaults:
    """The colour pipeline's goals (measured by ``demo`` on coloured inputs and by
    ``benchmarks/bench_colour.py``)."""

    #: FLIP of the LOD + base colour + normal map against the textured original, at most
    #: this fraction of the FLIP of the LOD carrying the colour only per vertex (what a
    #: simplifier alone keeps).
    goal_flip_ratio: float = 0.4
    #: Colour fidelity against analytic truth, CIEDE2000: mean and 99th percentile.
    goal_mean_de: float = 0.5
    goal_p99_de: float = 3.0
    #: Baking basecolor with normal, at most this multiple of the normal map alone.
    goal_time_ratio: float = 1.25


COLOUR = ColourDefaults()


@dataclass(frozen=True)
class ImageOutputDefaults:
    #: zlib level of every PNG written (0-9). Level 1 encodes a 2048² normal map about
    #: 1.7x faster than Pillow's default 6 for files about 15% larger (views and figures
    #: 0-5% larger): the demo writes a dozen images, and their encoding was most of its
    #: "write" stage.
    png_compress_level: int = 1
    #: Threads that encode and write a report's images at once, and that compare the
    #: views at once (zlib, FLIP and SSIM release the GIL); at most the process's native
    #: threads (``pipeline.comparison.image_threads``).
    threads: int = 2


IMAGE_OUTPUT = ImageOutputDefaults()
