"""Materials: one small class each, applied to a VTK actor.

A material sets the actor's Phong parameters and, for the mapped techniques, binds its
textures and injects its GLSL (``render/shaders/*.glsl``) through VTK shader
replacements. Every replacement writes back the VTK tag it extends, so VTK's own code
(lighting, the shadow pass) is still injected around it.

Where the GLSL goes (chosen so that no material collides with the replacements of
:mod:`meshlab_vis.render.shadows`, which a material's actor may also carry; VTK keeps one
replacement per tag and stage):

* vertex stage: declarations before ``//VTK::Normal::Dec``, code before
  ``//VTK::Normal::Impl``; displacement rewrites VTK's position and normal lines;
* fragment stage: declarations before ``//VTK::TCoord::Dec`` (after VTK's uniforms and
  samplers), the material's code before ``//VTK::Light::Impl`` (after VTK has built the
  interpolated normal and the colours, before any lighting), ``//VTK::TCoord::Impl``
  dropped so VTK does not multiply the maps into the lit colour.

Maps are sampled at ``s = uv * tiles`` (``tiles != 1`` repeats them: a tileable map over
many faces). Height maps hold h in [0, 1] with 1 at the polygon (the top surface); the
relief goes down to ``depth`` world units below it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from meshlab_vis.defaults import MATERIALS, SHADOWS
from meshlab_vis.errors import OptionError
from meshlab_vis.render import _vtk
from meshlab_vis.render.light import Light
from meshlab_vis.render.polydata import COLOUR_ARRAY
from meshlab_vis.render.shader_source import load_shader


@runtime_checkable
class Material(Protocol):
    """What :func:`meshlab_vis.render.scene.make_actor` draws a mesh with: every class of
    this module, or any object with a ``name`` and an ``apply(actor)`` that sets the
    actor's Phong parameters, textures and shader replacements."""

    name: str

    def apply(self, actor: "_vtk.vtkActor") -> None: ...


@dataclass(frozen=True)
class Surface:
    """Phong reflectance shared by every material (colours are linear RGB in [0, 1])."""

    color: tuple[float, float, float] = MATERIALS.surface_color
    ambient: float = 0.22
    diffuse: float = 0.85
    specular: float = 0.25
    specular_power: float = 24.0


def texture_from_array(texels: np.ndarray, *, interpolate: bool = True, mipmap: bool = True,
                       repeat: bool = False, anisotropy: float | None = None, srgb: bool = False) -> "_vtk.vtkTexture":
    """A linear VTK texture (``srgb``: an sRGB one, decoded to linear light by the GPU
    before filtering) from a map indexed ``[y, x]`` with y growing with v.

    texels : (h, w) or (h, w, c) uint8 or float in [0, 1] (floats are quantized to 8 bits,
    as the exported PNG is, so the render shows exactly what a user's engine will load).
    repeat : wrap coordinates outside [0, 1] (tiled maps) instead of clamping to the edge.
    anisotropy : the most samples of anisotropic filtering of a mipmapped map (1 = off;
    None = VTK's default, 4).
    """
    arr = np.asarray(texels)
    if arr.dtype != np.uint8:
        arr = np.round(np.clip(arr, 0.0, 1.0) * 255.0).astype(np.uint8)
    if arr.ndim == 2:
        arr = arr[..., None]
    h, w, c = arr.shape
    image = _vtk.vtkImageData()
    image.SetDimensions(w, h, 1)
    # VTK images are x-fastest from the bottom row: exactly the [y, x] (v up) order.
    scalars = _vtk.numpy_to_vtk(np.ascontiguousarray(arr.reshape(-1, c)), deep=True)
    scalars.SetName("texels")
    image.GetPointData().SetScalars(scalars)
    tex = _vtk.vtkTexture()
    tex.SetInputData(image)
    tex.SetColorModeToDirectScalars()
    tex.SetInterpolate(interpolate)
    tex.SetMipmap(mipmap)
    if anisotropy is not None:
        tex.SetMaximumAnisotropicFiltering(float(anisotropy))
    tex.SetRepeat(repeat)
    tex.SetEdgeClamp(not repeat)
    tex.SetUseSRGBColorSpace(bool(srgb))
    return tex


@dataclass(frozen=True)
class PhongMaterial:
    """Plain Phong shading with interpolated vertex normals (``flat=True``: per face)."""

    surface: Surface = Surface()
    flat: bool = False
    name: str = "phong"

    def apply(self, actor) -> None:
        prop = actor.GetProperty()
        s = self.surface
        prop.SetColor(*s.color)
        prop.SetAmbient(s.ambient)
        prop.SetDiffuse(s.diffuse)
        prop.SetSpecular(s.specular)
        prop.SetSpecularPower(s.specular_power)
        if self.flat:
            prop.SetInterpolationToFlat()
        else:
            prop.SetInterpolationToPhong()


@dataclass(frozen=True)
class MatteMaterial:
    """A matte colour: ``ambient`` of it from the ambient term, the rest diffuse, no
    specular, drawn with ``opacity`` (below 1: translucent). VTK's default interpolation;
    the shadow views' objects, drawn without normals, are lit by each face's normal."""

    color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    ambient: float = SHADOWS.ambient
    opacity: float = 1.0
    name: str = "matte"

    def apply(self, actor) -> None:
        prop = actor.GetProperty()
        prop.SetColor(*self.color)
        prop.SetAmbient(self.ambient)
        prop.SetDiffuse(1.0 - self.ambient)
        prop.SetSpecular(0.0)
        prop.SetOpacity(self.opacity)


# --------------------------------------------------------------------------- shader plumbing

#: VTK lines that displacement rewrites (post replacements: VTK has written them by then).
_DISPLACED_LINES = (
    ("vertexVCVSOutput = MCVCMatrix * vertexMC;", "displacement_position_vc.vs"),
    ("gl_Position = MCDCMatrix * vertexMC;", "displacement_position_dc.vs"),
    ("normalVCVSOutput = normalMatrix * normalMC;", "displacement_normal.vs"),
)
#: The last line of VTK's lighting loop (before it writes ambient + diffuse + specular):
#: the classic tangent-space shading replaces the two sums after it.
_LIT_LINE = "specular = specular * specularColor;"
#: The end of each use of light 0's colour in VTK's lighting loop (diffuse and specular,
#: with or without a shadow factor): replaced everywhere to scale the key light alone.
_KEY_LIGHT_USE = "lightColor0);"


@dataclass
class _Program:
    """What a material installs: textures, uniforms and GLSL snippet names (files under
    ``render/shaders``, concatenated in order at each place)."""

    textures: dict = field(default_factory=dict)  # sampler name -> (texels, repeat, mipmap[, srgb])
    vs_uniforms: dict = field(default_factory=dict)
    fs_uniforms: dict = field(default_factory=dict)
    vs_dec: list = field(default_factory=list)
    vs_begin: list = field(default_factory=list)  # first in main(), before VTK's code
    vs_impl: list = field(default_factory=list)
    vs_post: list = field(default_factory=list)  # (VTK line, snippet)
    # Knobs that select code, compiled in (name -> int) rather than uniforms: a software
    # rasterizer runs every side of a uniform branch.
    fs_defines: dict = field(default_factory=dict)
    fs_dec: list = field(default_factory=list)
    fs_impl: list = field(default_factory=list)
    fs_post: list = field(default_factory=list)  # (VTK text, snippet, replace all)
    # Write the lit colour sRGB-encoded (the colour materials light in linear light).
    srgb_output: bool = False
    # Vertex attributes the mapper feeds: shader name -> point array name.
    attributes: dict = field(default_factory=dict)


def _set_uniforms(uniforms, values: dict) -> None:
    """Custom uniforms: bools and ints as int, 3-tuples as vec3, the rest as float."""
    for name, value in values.items():
        if isinstance(value, (bool, int, np.integer)):
            uniforms.SetUniformi(name, int(value))
        elif np.ndim(value) == 1 and len(value) == 3:
            uniforms.SetUniform3f(name, [float(x) for x in value])
        else:
            uniforms.SetUniformf(name, float(value))


def _source(tag: str, names, defines: dict | None = None) -> str:
    """The tag written back first (VTK's code stays ahead of ours), then ``#define NAME
    value`` lines (each directive on its own line), then the snippets."""
    lines = [f"#define {name} {int(value)}" for name, value in (defines or {}).items()]
    return "\n".join([tag, *lines, *(load_shader(n) for n in names)])


def _install(actor, surface: Surface, program: _Program) -> None:
    """Phong parameters, textures, uniforms and shader replacements of ``program``."""
    PhongMaterial(surface).apply(actor)
    prop = actor.GetProperty()
    for name, (texels, repeat, mipmap, *srgb) in program.textures.items():
        prop.SetTexture(name, texture_from_array(texels, repeat=repeat, mipmap=mipmap,
                                                 anisotropy=MATERIALS.anisotropy, srgb=bool(srgb and srgb[0])))
    mapper = actor.GetMapper()
    for shader_name, array in program.attributes.items():
        poly = mapper.GetInput() if mapper is not None else None
        if poly is None or poly.GetPointData().GetArray(array) is None:
            raise OptionError(f"the {shader_name} attribute needs the mesh's {array!r} point array "
                              "(a mesh with vertex colours)")
        mapper.MapDataArrayToVertexAttribute(shader_name, array, _vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, -1)
    sp = actor.GetShaderProperty()
    _set_uniforms(sp.GetVertexCustomUniforms(), program.vs_uniforms)
    _set_uniforms(sp.GetFragmentCustomUniforms(), program.fs_uniforms)
    if program.vs_dec:
        sp.AddVertexShaderReplacement("//VTK::Normal::Dec", True, _source("//VTK::Normal::Dec", program.vs_dec), False)
    if program.vs_begin:
        sp.AddVertexShaderReplacement("//VTK::CustomBegin::Impl", True,
                                      _source("//VTK::CustomBegin::Impl", program.vs_begin), False)
    if program.vs_impl:
        sp.AddVertexShaderReplacement("//VTK::Normal::Impl", True, _source("//VTK::Normal::Impl", program.vs_impl), False)
    for line, name in program.vs_post:
        sp.AddVertexShaderReplacement(line, False, load_shader(name).rstrip("\n"), False)
    if program.fs_dec:
        sp.AddFragmentShaderReplacement("//VTK::TCoord::Dec", True,
                                        _source("//VTK::TCoord::Dec", program.fs_dec, program.fs_defines), False)
    if program.fs_impl:
        # The tag goes last here: our code must run before VTK's lighting.
        code = "\n".join([*(load_shader(n) for n in program.fs_impl), "//VTK::Light::Impl"])
        sp.AddFragmentShaderReplacement("//VTK::Light::Impl", True, code, False)
    for text, name, replace_all in program.fs_post:
        sp.AddFragmentShaderReplacement(text, False, load_shader(name).rstrip("\n"), replace_all)
    if program.srgb_output:
        sp.AddFragmentShaderReplacement("//VTK::TCoord::Impl", True, load_shader("srgb_output.fs"), False)
    elif program.textures:
        sp.AddFragmentShaderReplacement("//VTK::TCoord::Impl", True, load_shader("no_texture_modulation.fs"), False)


def _detail_program(tiles: float = 1.0, *, frame: bool = True) -> _Program:
    """The common start of every mapped material: uv (and its derivatives) and, with
    ``frame``, the per-vertex tangent and the fragment's tangent frame and eye vector."""
    if tiles <= 0:
        raise OptionError(f"tiles must be > 0, got {tiles}")
    prog = _Program(fs_uniforms={"mlvTiles": float(tiles)})
    prog.fs_dec.append("detail.fs.dec")
    prog.fs_impl.append("detail_begin.fs.impl")
    prog.fs_post.append((_KEY_LIGHT_USE, "key_light_scale.fs", True))
    if frame:
        prog.vs_dec.append("tangent_frame.vs.dec")
        prog.vs_impl.append("tangent_frame.vs.impl")
        prog.fs_dec.append("tangent_frame.fs.dec")
        prog.fs_impl.append("tangent_frame.fs.impl")
    return prog


def _map(prog: _Program, sampler: str, texels, tiles: float = 1.0, *, mipmap: bool = True) -> None:
    """Bind a map (repeated when tiled).

    mipmap : build the map's mip chain. Off for maps read only at level 0: in the vertex
        stage, where on llvmpipe every lookup into a mipmapped texture costs time in
        proportion to the map's texel count on each draw (about 35 ms per lookup per frame
        for a 256 x 256 map, whatever the mesh or the pixels covered) and returns noisy
        values, while the same lookups without mips cost nothing measurable and match the
        level-0 texels; and in the fragment stage's height-field marches, where a level-0
        lookup into a map without mips costs about a quarter of a lookup into the mipmapped
        map (2 against 5 ms per lookup per 1024 x 1024 frame, 19 ms with 4x anisotropic
        filtering).
    """
    if texels is None:
        raise OptionError(f"the material needs a {sampler} texture")
    prog.textures[sampler] = (np.asarray(texels), tiles != 1.0, mipmap)


def _albedo(prog: _Program, albedo, tiles: float) -> None:
    """Optional colour map, multiplied into the ambient and diffuse colours."""
    if albedo is not None:
        _map(prog, "albedoMap", albedo, tiles)
        prog.fs_impl.append("albedo_map.fs.impl")


def _normal_map(prog: _Program, normal_map, strength: float, tiles: float) -> None:
    """Tangent-space normal map perturbing the view-space normal VTK lights."""
    _map(prog, "normalMap", normal_map, tiles)
    prog.fs_uniforms["mlvNormalStrength"] = float(strength)
    prog.fs_impl.append("normal_map.fs.impl")


def _height(prog: _Program, height, depth: float, world_per_uv: float, tiles: float, *,
            mipmap: bool = True) -> None:
    """Height map and the scale that turns relief depth into a uv offset.

    mipmap : off for the marches of parallax and relief mapping, which read level 0
        (``mlvDepthAt``); see :func:`_map`."""
    if world_per_uv <= 0:
        raise OptionError(f"world_per_uv must be > 0, got {world_per_uv}")
    _map(prog, "heightMap", height, tiles, mipmap=mipmap)
    prog.fs_uniforms.update(mlvDepth=float(depth), mlvWorldPerUV=float(world_per_uv),
                            mlvPerDepth=float(depth) / float(world_per_uv))


def _top_depth(height) -> float:
    """Depth below the polygon (1 - h) of the map's highest texel as the GPU holds it (8-bit
    levels); no mip level rises above it."""
    texels = np.asarray(height)
    top = texels.max() / 255.0 if texels.dtype == np.uint8 else np.round(np.clip(texels.max(), 0.0, 1.0) * 255.0) / 255.0
    return float(1.0 - top)


# --------------------------------------------------------------------------- normal maps


@dataclass(frozen=True, eq=False)
class NormalMapMaterial:
    """Tangent-space normal mapping: the fragment stage perturbs the view-space normal
    that VTK's lighting (every light, the shadow pass) then uses.

    normal_map : (h, w, 3) colours in [0, 1] or uint8 (rgb = n / 2 + 1/2, OpenGL +Y), indexed
    ``[y, x]`` with y growing with v. strength scales the map's x and y (1 = as baked).
    albedo : optional (h, w, 3) colour map. The mesh needs per-vertex ``tangent4`` (xyz, w)
    and texture coordinates.
    """

    normal_map: np.ndarray
    strength: float = 1.0
    surface: Surface = Surface()
    tiles: float = 1.0
    albedo: np.ndarray | None = None
    name: str = "normal_map"

    def apply(self, actor) -> None:
        prog = _detail_program(self.tiles)
        _albedo(prog, self.albedo, self.tiles)
        _normal_map(prog, self.normal_map, self.strength, self.tiles)
        _install(actor, self.surface, prog)


@dataclass(frozen=True, eq=False)
class TangentSpaceNormalMapMaterial:
    """Normal mapping as in the classic shader: the vertex stage builds the TBN from
    normal, tangent (w = handedness) and their cross product and moves the key light's
    and the eye's directions into tangent space; the fragment stage decodes the map
    (2 rgb - 1) and evaluates Phong (ambient + diffuse + specular^shininess) there.

    light : the scene's key :class:`~meshlab_vis.render.light.Light` (its position and fill
        intensity; the key must be VTK light 0 and positional, as
        :func:`~meshlab_vis.render.scene.make_lights` makes it). VTK's lighting loop still
        runs, so the shadow pass's key-light factor is applied.
    """

    normal_map: np.ndarray
    light: Light
    strength: float = 1.0
    surface: Surface = Surface()
    tiles: float = 1.0
    name: str = "normal_map_tangent_space"

    def apply(self, actor) -> None:
        prog = _Program(fs_uniforms={"mlvTiles": float(self.tiles), "mlvNormalStrength": float(self.strength),
                                     "mlvFill": (self.light.fill,) * 3},
                        vs_uniforms={"mlvKeyLightMC": tuple(map(float, self.light.position))})
        _map(prog, "normalMap", self.normal_map, self.tiles)
        prog.vs_dec.append("tangent_space_light.vs.dec")
        prog.vs_impl.append("tangent_space_light.vs.impl")
        prog.fs_dec.append("tangent_space_phong.fs.dec")
        prog.fs_post.append((_LIT_LINE, "tangent_space_phong.fs", False))
        _install(actor, self.surface, prog)


@dataclass(frozen=True, eq=False)
class ObjectSpaceNormalMapMaterial:
    """Object-space normal mapping: the map stores model-space normals (rgb = n / 2 + 1/2);
    no tangents are needed, but the map fits one mesh in one pose only."""

    normal_map: np.ndarray
    surface: Surface = Surface()
    name: str = "normal_map_object_space"

    def apply(self, actor) -> None:
        prog = _detail_program(frame=False)
        _map(prog, "normalMap", self.normal_map)
        prog.fs_impl.append("object_normal_map.fs.impl")
        _install(actor, self.surface, prog)


# --------------------------------------------------------------------------- bump mapping


@dataclass(frozen=True, eq=False)
class BumpOffsetMaterial:
    """Blinn bump mapping from stored offsets: n' = n + bu T + bv B.

    offsets : (h, w, 2) float in [-1, 1], (bu, bv) divided by ``scale`` (stored as
        rg = b / 2 + 1/2).
    scale : offsets in the shader are ``scale * stored``.
    renormalize : normalize n' before lighting (off: Blinn's small-offset form, used as is).
    """

    offsets: np.ndarray
    scale: float = 1.0
    renormalize: bool = True
    surface: Surface = Surface()
    tiles: float = 1.0
    name: str = "bump_offsets"

    def apply(self, actor) -> None:
        prog = _detail_program(self.tiles)
        off = np.asarray(self.offsets, dtype=np.float64)
        rgb = np.concatenate([off * 0.5 + 0.5, np.full(off.shape[:2] + (1,), 0.5)], axis=2)
        _map(prog, "bumpMap", rgb, self.tiles)
        prog.fs_uniforms["mlvBumpScale"] = float(self.scale)
        prog.fs_defines["MLV_RENORMALIZE"] = int(self.renormalize)
        prog.fs_impl.append("bump_offsets.fs.impl")
        _install(actor, self.surface, prog)


@dataclass(frozen=True, eq=False)
class HeightBumpMaterial:
    """Blinn bump mapping from a height field: (bu, bv) = -scale grad(depth h), by finite
    differences of the map along u and v, one texel apart.

    height : (h, w) float in [0, 1]. depth : world height of h = 1 (relief amplitude).
    world_per_uv : world length of one uv unit on the mesh (2 on the [-1, 1]^2 plane).
    """

    height: np.ndarray
    depth: float
    world_per_uv: float = 1.0
    scale: float = 1.0
    renormalize: bool = True
    surface: Surface = Surface()
    tiles: float = 1.0
    name: str = "bump_height"

    def apply(self, actor) -> None:
        prog = _detail_program(self.tiles)
        _height(prog, self.height, self.depth, self.world_per_uv, self.tiles)
        prog.fs_uniforms["mlvBumpScale"] = float(self.scale)
        prog.fs_defines["MLV_RENORMALIZE"] = int(self.renormalize)
        prog.fs_impl.append("bump_height.fs.impl")
        _install(actor, self.surface, prog)


# --------------------------------------------------------------------------- displacement


@dataclass(frozen=True, eq=False)
class DisplacementMaterial:
    """Per-vertex displacement in the vertex shader: p' = p + n (scale (h - midlevel) +
    bias), normals recomputed from the height field's gradient. Detail finer than the
    mesh's vertices is lost: it needs dense tessellation.

    height : (h, w) float in [0, 1]. world_per_uv : world length of one uv unit.
    """

    height: np.ndarray
    scale: float
    midlevel: float = MATERIALS.displacement_midlevel
    bias: float = 0.0
    world_per_uv: float = 1.0
    surface: Surface = Surface()
    tiles: float = 1.0
    name: str = "displacement"

    def apply(self, actor) -> None:
        if self.world_per_uv <= 0:
            raise OptionError(f"world_per_uv must be > 0, got {self.world_per_uv}")
        prog = _Program()
        # Level 0 only (textureLod in the vertex stage): no mips, see _map.
        _map(prog, "heightMap", self.height, self.tiles, mipmap=False)
        prog.vs_uniforms.update(mlvTiles=float(self.tiles), mlvDispScale=float(self.scale),
                                mlvMidlevel=float(self.midlevel), mlvDispBias=float(self.bias),
                                mlvWorldPerUV=float(self.world_per_uv))
        prog.vs_dec.append("displacement.vs.dec")
        prog.vs_begin.append("displacement.vs.impl")
        prog.vs_post.extend(_DISPLACED_LINES)
        _install(actor, self.surface, prog)


# --------------------------------------------------------------------------- parallax


@dataclass(frozen=True, eq=False)
class ParallaxMaterial:
    """Parallax mapping: the uv is shifted along the view direction by the depth under it
    (one height lookup), then the normal map is applied at the shifted uv.

    height : (h, w) float in [0, 1] (1 = polygon). normal_map : the relief's tangent-space
    map. depth : world depth of h = 0. offset_limiting : do not divide the offset by the
    view's cosine (bounded offsets at grazing angles, Welsh 2004).
    """

    height: np.ndarray
    normal_map: np.ndarray
    depth: float
    world_per_uv: float = 1.0
    offset_limiting: bool = True
    surface: Surface = Surface()
    tiles: float = 1.0
    albedo: np.ndarray | None = None
    name: str = "parallax"

    def apply(self, actor) -> None:
        prog = _detail_program(self.tiles)
        _height(prog, self.height, self.depth, self.world_per_uv, self.tiles, mipmap=False)
        prog.fs_defines["MLV_OFFSET_LIMIT"] = int(self.offset_limiting)
        prog.fs_dec.append("parallax.fs.dec")
        prog.fs_impl.append("parallax.fs.impl")
        _albedo(prog, self.albedo, self.tiles)
        _normal_map(prog, self.normal_map, 1.0, self.tiles)
        _install(actor, self.surface, prog)


@dataclass(frozen=True, eq=False)
class ReliefMaterial:
    """Parallax occlusion / relief mapping: a ray march through the height field in the
    fragment shader (linear steps from ``min_steps`` at normal incidence to ``max_steps``
    at grazing angles, then ``refine_steps`` bisections and the crossing of the ray with
    the straight line between the map's depths at the last bracket's ends, exact for a
    planar height field), optional self-shadowing by a second march towards the key
    light, and a discard of rays that leave the uv square [0, 1]^2 (``clip_uv``: the
    silhouette of the relief at the polygon's edges). The step and refinement counts and
    ``clip_uv`` are compiled into the shader; the height map is read at level 0 (bound
    without mips).

    The shadow march runs only where the key light reaches the fragment (inside its cone,
    in front of the polygon) and only up to the map's highest texel, in steps of at most
    ``1 / shadow_steps`` of the relief depth (``shadow_steps`` lookups from the deepest
    point, one or two from points near the top); it stops once the point is in full
    shadow. ``shadow_softness``: depth (fraction of the relief depth) over which the
    shadow fades in.
    """

    height: np.ndarray
    normal_map: np.ndarray
    depth: float
    world_per_uv: float = 1.0
    min_steps: int = MATERIALS.relief_min_steps
    max_steps: int = MATERIALS.relief_max_steps
    refine_steps: int = MATERIALS.relief_refine_steps
    self_shadow: bool = True
    shadow_steps: int = MATERIALS.relief_shadow_steps
    shadow_softness: float = MATERIALS.relief_shadow_softness
    clip_uv: bool = True
    surface: Surface = Surface()
    tiles: float = 1.0
    albedo: np.ndarray | None = None
    name: str = "relief"

    def apply(self, actor) -> None:
        if not 1 <= self.min_steps <= self.max_steps:
            raise OptionError(f"relief steps need 1 <= min_steps <= max_steps, got {self.min_steps}, {self.max_steps}")
        if self.refine_steps < 0:
            raise OptionError(f"refine_steps must be >= 0, got {self.refine_steps}")
        prog = _detail_program(self.tiles)
        _height(prog, self.height, self.depth, self.world_per_uv, self.tiles, mipmap=False)
        prog.fs_uniforms.update(mlvMinSteps=float(self.min_steps), mlvMaxSteps=float(self.max_steps))
        prog.fs_defines.update(MLV_REFINE_STEPS=int(self.refine_steps), MLV_CLIP_UV=int(self.clip_uv))
        prog.fs_dec.append("relief.fs.dec")
        prog.fs_impl.append("relief.fs.impl")
        if self.self_shadow:
            if self.shadow_steps < 1:
                raise OptionError(f"shadow_steps must be >= 1, got {self.shadow_steps}")
            prog.fs_uniforms.update(mlvShadowSteps=float(self.shadow_steps),
                                    mlvShadowSoftness=float(self.shadow_softness),
                                    mlvTopDepth=_top_depth(self.height),
                                    # Tolerance for the hit's depth error: half the widest bracket
                                    # left by the bisections of the coarsest (min_steps) march
                                    # (the hit lies inside it, exactly where the map is planar).
                                    mlvShadowBias=0.5 / (self.min_steps * 2.0 ** self.refine_steps))
            prog.fs_impl.append("relief_shadow.fs.impl")
        _albedo(prog, self.albedo, self.tiles)
        _normal_map(prog, self.normal_map, 1.0, self.tiles)
        _install(actor, self.surface, prog)


# --------------------------------------------------------------------------- colour maps


@dataclass(frozen=True, eq=False)
class AlbedoMaterial:
    """Phong with a colour map (the reference views' material)."""

    albedo: np.ndarray
    surface: Surface = Surface()
    tiles: float = 1.0
    name: str = "albedo"

    def apply(self, actor) -> None:
        prog = _detail_program(self.tiles, frame=False)
        _albedo(prog, self.albedo, self.tiles)
        _install(actor, self.surface, prog)


@dataclass(frozen=True, eq=False)
class SpecularMapMaterial:
    """A greyscale map (h, w) in [0, 1] multiplying the specular term (optionally over a
    normal map)."""

    specular_map: np.ndarray
    normal_map: np.ndarray | None = None
    surface: Surface = Surface()
    tiles: float = 1.0
    albedo: np.ndarray | None = None
    name: str = "specular_map"

    def apply(self, actor) -> None:
        prog = _detail_program(self.tiles, frame=self.normal_map is not None)
        _map(prog, "specularMap", self.specular_map, self.tiles)
        prog.fs_impl.append("specular_map.fs.impl")
        _albedo(prog, self.albedo, self.tiles)
        if self.normal_map is not None:
            _normal_map(prog, self.normal_map, 1.0, self.tiles)
        _install(actor, self.surface, prog)


@dataclass(frozen=True, eq=False)
class AlphaMapMaterial:
    """Alpha test: texels of ``alpha`` (h, w) in [0, 1] below ``threshold`` are discarded
    (also in the shadow baker, so the cut-out casts the shadow). Double-sided: no
    culling, back faces lit with the flipped normal (VTK's two-sided lighting)."""

    alpha: np.ndarray
    threshold: float = MATERIALS.alpha_threshold
    albedo: np.ndarray | None = None
    surface: Surface = Surface()
    tiles: float = 1.0
    name: str = "alpha_map"

    def apply(self, actor) -> None:
        prog = _detail_program(self.tiles, frame=False)
        _map(prog, "alphaMap", self.alpha, self.tiles)
        prog.fs_uniforms["mlvAlphaThreshold"] = float(self.threshold)
        prog.fs_impl.append("alpha_map.fs.impl")
        _albedo(prog, self.albedo, self.tiles)
        _install(actor, self.surface, prog)
        actor.GetProperty().BackfaceCullingOff()
        actor.GetProperty().FrontfaceCullingOff()


@dataclass(frozen=True, eq=False)
class LightMapMaterial:
    """A baked lighting texture (h, w, 3) on the mesh's atlas uv, multiplied into the lit
    colour (``strength`` 0 = off, 1 = as baked)."""

    light_map: np.ndarray
    strength: float = 1.0
    surface: Surface = Surface()
    albedo: np.ndarray | None = None
    name: str = "light_map"

    def apply(self, actor) -> None:
        prog = _detail_program(frame=False)
        _map(prog, "lightMap", self.light_map)
        prog.fs_uniforms["mlvLightMapStrength"] = float(self.strength)
        prog.fs_impl.append("light_map.fs.impl")
        _albedo(prog, self.albedo, 1.0)
        _install(actor, self.surface, prog)


# --------------------------------------------------------------------------- base colour


@dataclass(frozen=True, eq=False)
class BaseColorMaterial:
    """Phong with the surface's base colour as the diffuse (and ambient) reflectivity, lit
    in linear light and written sRGB-encoded: the textured original and the LOD with its
    baked ``basecolor`` map, optionally with the tangent-space normal map (the textured,
    normal-mapped LOD).

    base_color_map : (h, w, 3|4) sRGB colours (uint8, or floats in [0, 1]) indexed
        ``[y, x]`` with y growing with v, or None; bound as an sRGB texture.
    factor : linear RGB multiplying the colour (a material's ``base_color``).
    vertex_colours : multiply by the mesh's interpolated vertex colours (the point array
        ``polydata.COLOUR_ARRAY``, linear RGBA).
    normal_map : optional tangent-space normal map as :class:`NormalMapMaterial`'s (the
        mesh then needs tangents).
    Texture coordinates are needed for either map.
    """

    base_color_map: np.ndarray | None = None
    factor: tuple[float, float, float] = (1.0, 1.0, 1.0)
    vertex_colours: bool = False
    normal_map: np.ndarray | None = None
    strength: float = 1.0
    surface: Surface = Surface(color=(1.0, 1.0, 1.0))
    tiles: float = 1.0
    name: str = "base_color"

    def apply(self, actor) -> None:
        mapped = self.base_color_map is not None or self.normal_map is not None
        prog = _detail_program(self.tiles, frame=self.normal_map is not None) if mapped else _Program()
        prog.srgb_output = True
        prog.fs_uniforms["mlvBaseFactor"] = tuple(float(c) for c in self.factor)
        prog.fs_defines.update(MLV_BASE_MAP=int(self.base_color_map is not None),
                               MLV_VERTEX_COLOUR=int(self.vertex_colours))
        if self.vertex_colours:
            prog.vs_dec.append("vertex_colour.vs.dec")
            prog.vs_impl.append("vertex_colour.vs.impl")
            prog.attributes["mlvColourMC"] = COLOUR_ARRAY
        prog.fs_dec.append("base_colour.fs.dec")
        if self.base_color_map is not None:
            texels = np.asarray(self.base_color_map)
            prog.textures["baseColorMap"] = (texels[..., :3], self.tiles != 1.0, True, True)
        prog.fs_impl.append("base_colour.fs.impl")
        if self.normal_map is not None:
            _normal_map(prog, self.normal_map, self.strength, self.tiles)
        _install(actor, self.surface, prog)
