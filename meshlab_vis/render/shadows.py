"""Shadow maps in VTK: bias, PCF kernels, PCSS and a multi-sample area light.

VTK's ``vtkShadowMapBakerPass`` renders the depth from each shadow light; its
``vtkShadowMapPass`` injects a lookup into every actor's shader. We keep both passes
(and their caching: the baker re-renders only when a light or a prop changed) but build
the pass chain ourselves, camera -> [baker, shadow, translucent, volumetric, overlay],
so translucent actors are drawn, and replace the pass's exponential test with our own
lookup (``shaders/shadow_map_lookup.glsl``) through per-actor post replacements: a depth
compare with constant + slope-scaled bias, PCF kernels, PCSS, and a fix for the light
camera's aspect ratio in non-square viewports. VTK's per-light attenuation code is
replaced by the exact, cheaper code for the techniques' lights (:func:`plain_light_code`).

Each technique is one small class. A :class:`ShadowView` draws a
:class:`~meshlab_vis.render.shadow_scene.ShadowScene` off-screen with one technique,
either shaded (``mode="lit"``) or as a visibility mask (``mode="mask"``: red = light
reaching the visible point, green = covered) that the ray-traced reference compares with.
"""

from __future__ import annotations

import time
from typing import Protocol, runtime_checkable

import numpy as np

from meshlab_vis.defaults import SHADOWS
from meshlab_vis.errors import OptionError
from meshlab_vis.render import _vtk
from meshlab_vis.render.light import Light
from meshlab_vis.render.materials import MatteMaterial
from meshlab_vis.render.readback import read_buffer
from meshlab_vis.render.scene import make_actor, vtk_light
from meshlab_vis.render.shader_source import load_shader
from meshlab_vis.render.shadow_scene import Camera, SceneMesh, ShadowScene

#: PCF kernels by name -> the shader's ``MLV_KERNEL``.
KERNELS = {"1": 0, "3x3": 1, "5x5": 2, "poisson": 3}

#: Shader replacements of every shadow-mapped actor: (tag, pre?, shader file).
_MAP_REPLACEMENTS = (
    ("//VTK::Normal::Dec", True, "shadow_globals"),
    ("//VTK::Normal::Impl", True, "shadow_normal_capture"),
    ("vec2 calcShadow(in vec4 vert,", False, "shadow_map_lookup"),
    ("//VTK::Light::Impl", False, "shadow_output"),
    ("//VTK::System::Dec", False, "shadow_extensions"),
)


_LOOKUP_TAG = _MAP_REPLACEMENTS[2][0]


def lookup_source(kernel: str, pcss: bool, radius: float = 1.0, gather: bool = True) -> str:
    """The shadow-map lookup's shader text for one kernel (and PCSS or not).

    The choice is compiled in (``#define``), not a uniform: a software rasterizer runs
    every side of a uniform branch, so a runtime choice costs all kernels per fragment.
    With ``gather``, box kernels at a tap spacing (``radius``) of 1 texel read their taps
    by gathers of 2 x 2 texels (the same taps and compares: on llvmpipe the 3x3 box then
    costs about 25% less, the 5x5 box a few percent). The text starts on a new line: the
    directives must begin their lines.
    """
    gather = gather and kernel in ("3x3", "5x5") and float(radius) == 1.0
    return (f"\n#define MLV_KERNEL {KERNELS[kernel]}\n#define MLV_PCSS {int(bool(pcss))}\n"
            f"#define MLV_GATHER {int(gather)}\n" + load_shader("shadow_map_lookup"))


# --------------------------------------------------------------------------- the protocols


@runtime_checkable
class TechniqueView(Protocol):
    """What a shadow technique draws into: a :class:`ShadowView`, or
    :class:`~meshlab_vis.render.live_shadows.LiveShadows` over a caller's renderer.

    Attributes
    ----------
    scene : ShadowScene
        The meshes (as plain data) and the light.
    renderer, window
        The vtkRenderer the actors are in and its vtkRenderWindow.
    actors : list of vtkActor
        One per scene mesh drawn (the technique adds its shader code to theirs).
    """

    scene: ShadowScene
    renderer: object
    window: object
    actors: list


@runtime_checkable
class ShadowTechnique(Protocol):
    """A shadow technique: :class:`NoShadows`, :class:`ShadowMap`, :class:`PCSS`,
    :class:`MultiSampleAreaLight`,
    :class:`~meshlab_vis.render.shadow_volumes.ShadowVolumes`.

    An instance belongs to one view once installed (it holds that window's GPU state).

    Attributes
    ----------
    label : str
        Names the technique and its settings in reports and file names.
    needs_stencil : bool
        The window needs a stencil buffer (asked before its first frame).
    """

    label: str
    needs_stencil: bool

    def install(self, view: TechniqueView) -> None:
        """Add the technique's lights, render passes, layers and shader code to the view."""

    def before_render(self, view: TechniqueView, mode: str) -> None:
        """Per-frame state before the view draws ``mode`` ("lit" or "mask")."""

    def after_render(self, view: TechniqueView) -> None:
        """Per-frame bookkeeping after the view drew."""

    def move_light(self, view: TechniqueView, light: Light) -> None:
        """Move the technique's lights to ``light`` (same kind and radius)."""

    def release(self, view: TechniqueView) -> None:
        """Free the GPU resources the technique holds in the view's window."""


# --------------------------------------------------------------------------- scene -> VTK


def scene_actor(sm: SceneMesh) -> "_vtk.vtkActor":
    """The actor of one scene mesh: its colour and opacity, matte
    (:class:`~meshlab_vis.render.materials.MatteMaterial`, ambient ``SHADOWS.ambient``),
    positions and triangles only, uploaded exactly (shadow-volume caps must get
    bit-identical depths)."""
    material = MatteMaterial(tuple(sm.color), ambient=SHADOWS.ambient, opacity=sm.opacity)
    return make_actor(sm.mesh, material, attributes=False, exact_positions=True)


def plain_light_code(actors, lights: list) -> None:
    """Give the actors' shaders exact, cheaper code for the lights' attenuation.

    VTK writes the same code for every light: both sides of ``lightPositional == 0`` (a
    uniform branch: a software rasterizer runs both), distance attenuation
    ``1 / (a + b d + c d^2)``, and for a spot light a cosine of its cone angle and
    ``pow(coneDot, exponent)`` per fragment. The lights of the shadow techniques
    (:func:`~meshlab_vis.render.scene.vtk_light`) are directional, or spot lights with
    exponent 0 and attenuation (1, 0, 0): for them that code computes the direction
    towards the light and a cone test, which ``shaders/shadow_light_spot.glsl`` and
    ``shadow_light_directional.glsl`` compute without the rest (the same values; the cone's cosine is a uniform). Each replaces the
    text VTK writes for its light (``shadow_light_vtk.glsl``, VTK 9's text); lights of
    other kinds keep VTK's code, and so does every light if VTK writes other text. An
    actor whose material has no specular term (the ground) skips the specular power per
    light (``shadow_light_no_specular.glsl``): VTK multiplies that sum by 0.

    Parameters
    ----------
    actors : list of vtkActor
    lights : list of vtkLight, in the renderer's order (VTK's light index)
    """
    vtk_text = load_shader("shadow_light_vtk").rstrip("\n")
    cone = None
    for i, vl in enumerate(lights):
        if not vl.GetPositional():
            ours = "shadow_light_directional"
        elif (vl.GetExponent() == 0.0 and tuple(vl.GetAttenuationValues()) == (1.0, 0.0, 0.0)
              and vl.GetConeAngle() < 90.0 and cone in (None, vl.GetConeAngle())):
            ours, cone = "shadow_light_spot", vl.GetConeAngle()
        else:
            continue
        text = load_shader(ours).rstrip("\n")
        for a in actors:
            a.GetShaderProperty().AddFragmentShaderReplacement(
                vtk_text.replace("LIGHT_INDEX", str(i)), False, text.replace("LIGHT_INDEX", str(i)), False)
    if cone is not None:
        for a in actors:
            set_uniforms(a, mlvConeCos=float(np.cos(np.radians(cone))))
    vtk_specular = load_shader("shadow_light_vtk_specular").rstrip("\n")
    for a in actors:
        if a.GetProperty().GetSpecular() == 0.0:
            a.GetShaderProperty().AddFragmentShaderReplacement(
                vtk_specular, False, load_shader("shadow_light_no_specular").rstrip("\n"), True)


def set_uniforms(actor, **values) -> None:
    """Set custom fragment uniforms: ints (and bools) as int, the rest as float."""
    u = actor.GetShaderProperty().GetFragmentCustomUniforms()
    for name, value in values.items():
        if isinstance(value, (bool, int, np.integer)):
            u.SetUniformi(name, int(value))
        else:
            u.SetUniformf(name, float(value))


# --------------------------------------------------------------------------- techniques


class NoShadows:
    """VTK's default rendering, no shadows: the baseline for frame-time ratios."""

    label = "none"
    needs_stencil = False
    #: Replace VTK's light code with the exact, cheaper one (:func:`plain_light_code`).
    plain_lights = True

    def install(self, view: TechniqueView) -> None:
        light = vtk_light(view.scene.light)
        view.renderer.AddLight(light)
        for a in view.actors:
            for tag, pre, name in _MAP_REPLACEMENTS[:2] + _MAP_REPLACEMENTS[3:]:
                a.GetShaderProperty().AddFragmentShaderReplacement(tag, pre, load_shader(name), False)
        if self.plain_lights:
            plain_light_code(view.actors, [light])

    def before_render(self, view: TechniqueView, mode: str) -> None:
        for a in view.actors:
            set_uniforms(a, mlvOutputMode=int(mode == "mask"))

    def after_render(self, view: TechniqueView) -> None:
        pass

    def move_light(self, view: TechniqueView, light: Light) -> None:
        _move_vtk_lights(view.renderer, [vtk_light(light)])

    def release(self, view: TechniqueView) -> None:
        pass


def _move_vtk_lights(renderer, new: list) -> None:
    """Give the renderer's lights the placement of ``new`` (same count and order)."""
    lights = renderer.GetLights()
    for i, nl in enumerate(new):
        vl = lights.GetItemAsObject(i)
        vl.SetPosition(nl.GetPosition())
        vl.SetFocalPoint(nl.GetFocalPoint())


class ShadowMap:
    """Two-pass shadow map with constant + slope-scaled bias and PCF.

    Parameters
    ----------
    resolution : int, texels
        Side of the square shadow map (64 to 4096).
    kernel : "1", "3x3", "5x5" or "poisson"
        PCF kernel: one tap (hard), a box of taps, or 32 taps of a Poisson disk rotated
        per pixel.
    radius : float, texels
        Tap spacing of the box kernels, radius of the Poisson disk.
    bias_constant : float, world units
        Constant depth bias along the light's view axis.
    bias_slope : float
        Slope-scaled bias: multiples of the receiver's depth change across one texel.
    receiver_plane : bool
        Compare each tap with the receiver's plane extended to that texel instead of the
        fragment's own depth (wide kernels then need no larger bias).

    Attributes
    ----------
    bakes : int
        How many frames re-rendered the shadow map (the cache counter: moving only the
        camera leaves it unchanged).
    """

    needs_stencil = False
    #: Replace VTK's light code with the exact, cheaper one (:func:`plain_light_code`).
    plain_lights = True

    def __init__(self, resolution: int = SHADOWS.resolution, kernel: str = SHADOWS.kernel,
                 radius: float | None = None, bias_constant: float = SHADOWS.bias_constant,
                 bias_slope: float = SHADOWS.bias_slope, receiver_plane: bool = SHADOWS.receiver_plane):
        if not SHADOWS.min_resolution <= int(resolution) <= SHADOWS.max_resolution:
            raise OptionError(f"shadow map resolution must be in {SHADOWS.min_resolution}..{SHADOWS.max_resolution}, "
                              f"got {resolution}")
        if kernel not in KERNELS:
            raise OptionError(f"PCF kernel must be one of {', '.join(KERNELS)}; got {kernel!r}")
        self.resolution = int(resolution)
        self.kernel = kernel
        self.radius = float(radius if radius is not None else (SHADOWS.poisson_radius if kernel == "poisson" else 1.0))
        if self.radius <= 0:
            raise OptionError(f"PCF radius must be > 0 texels, got {self.radius}")
        self.bias_constant = float(bias_constant)
        self.bias_slope = float(bias_slope)
        self.receiver_plane = bool(receiver_plane)
        self.bakes = 0
        self.baker = None
        self._aspect = None

    @property
    def label(self) -> str:
        return f"shadowmap_{self.resolution}_{self.kernel}"

    # -- setup
    def shadow_lights(self, light: Light) -> list:
        return [vtk_light(light)]

    def install(self, view: TechniqueView) -> None:
        lights = self.shadow_lights(view.scene.light)
        for vl in lights:
            view.renderer.AddLight(vl)
        self.baker = _vtk.vtkShadowMapBakerPass()
        self.baker.SetResolution(self.resolution)
        shadow = _vtk.vtkShadowMapPass()
        shadow.SetShadowMapBakerPass(self.baker)
        # Our own chain: VTK's default puts the shadow pass after the translucent step,
        # which makes translucent actors vanish.
        passes = _vtk.vtkRenderPassCollection()
        for p in (self.baker, shadow, _vtk.vtkTranslucentPass(), _vtk.vtkVolumetricPass(), _vtk.vtkOverlayPass()):
            passes.AddItem(p)
        seq = _vtk.vtkSequencePass()
        seq.SetPasses(passes)
        cam_pass = _vtk.vtkCameraPass()
        cam_pass.SetDelegatePass(seq)
        view.renderer.SetPass(cam_pass)
        self._keep = (shadow, seq, cam_pass, passes)
        for a in view.actors:
            sp = a.GetShaderProperty()
            for tag, pre, name in _MAP_REPLACEMENTS:
                text = self.lookup() if tag == _LOOKUP_TAG else load_shader(name)
                sp.AddFragmentShaderReplacement(tag, pre, text, False)
            set_uniforms(a, **self.uniforms(view.scene))
        if self.plain_lights:
            plain_light_code(view.actors, lights)

    #: Percentage-closer soft shadows (a compile-time choice of the lookup).
    pcss = False
    #: Box kernels at spacing 1 read 2 x 2 texel gathers (see :func:`lookup_source`).
    gather = True

    def lookup(self) -> str:
        """The lookup's shader text for this technique's kernel."""
        return lookup_source(self.kernel, self.pcss, self.radius, self.gather)

    def uniforms(self, scene: ShadowScene) -> dict:
        return dict(mlvRadius=self.radius, mlvBiasConstant=self.bias_constant,
                    mlvBiasSlope=self.bias_slope, mlvReceiverPlane=int(self.receiver_plane),
                    mlvLightRadius=scene.light.radius, mlvPcssMaxRadius=SHADOWS.pcss_max_radius,
                    mlvAspect=1.0, mlvOutputMode=0)

    def set_resolution(self, resolution: int, view: TechniqueView) -> None:
        """Change the map size (the baker allocates its maps once: release them)."""
        if int(resolution) != self.resolution:
            self.resolution = int(resolution)
            self.baker.ReleaseGraphicsResources(view.window)
            self.baker.SetResolution(self.resolution)
            # The baker re-bakes only if a light or prop is newer than its last bake; its
            # maps are gone now, so make it bake (the shadow pass would read freed maps).
            view.renderer.GetLights().GetItemAsObject(0).Modified()

    def configure(self, view: TechniqueView, **options) -> None:
        """Change kernel / radius / bias options between frames (no re-bake needed; a new
        kernel or radius recompiles the lookup)."""
        for k, v in options.items():
            if not hasattr(self, k) or k in ("bakes", "baker", "pcss", "gather"):
                raise OptionError(f"unknown shadow-map option {k!r}")
            if k == "kernel" and v not in KERNELS:
                raise OptionError(f"PCF kernel must be one of {', '.join(KERNELS)}; got {v!r}")
            setattr(self, k, v)
        if "kernel" in options and "radius" not in options:
            self.radius = SHADOWS.poisson_radius if self.kernel == "poisson" else 1.0
        for a in view.actors:
            if "kernel" in options or "radius" in options:
                a.GetShaderProperty().AddFragmentShaderReplacement(_LOOKUP_TAG, False, self.lookup(), False)
            set_uniforms(a, **{k: v for k, v in self.uniforms(view.scene).items()
                               if k not in ("mlvAspect", "mlvOutputMode")})

    # -- per frame
    def before_render(self, view: TechniqueView, mode: str) -> None:
        w, h = view.renderer.GetSize()
        aspect = w / h
        for a in view.actors:
            set_uniforms(a, mlvOutputMode=int(mode == "mask"), mlvAspect=aspect)

    def move_light(self, view: TechniqueView, light: Light) -> None:
        """Move the light(s); the next frame re-bakes (the lights are newer than the map)."""
        _move_vtk_lights(view.renderer, self.shadow_lights(light))

    def after_render(self, view: TechniqueView) -> None:
        # The baker counts the props it drew; zero on frames that reused the map.
        if self.baker.GetNumberOfRenderedProps() > 0:
            self.bakes += 1

    def release(self, view: TechniqueView) -> None:
        """Free the baker's shadow maps."""
        if self.baker is not None:
            self.baker.ReleaseGraphicsResources(view.window)


class PCSS(ShadowMap):
    """Percentage-closer soft shadows from the scene's spherical light.

    A blocker search (16 rotated Poisson taps over the region through which the light can
    be occluded) gives the mean blocker depth, similar triangles the penumbra width, and a
    16-tap Poisson PCF of that radius the visibility. Both start with probe taps and stop
    there where the probes agree (see ``shaders/shadow_map_lookup.glsl``). Needs a spot
    light with ``radius > 0``.
    """

    def __init__(self, resolution: int = SHADOWS.resolution, **kw):
        kw.setdefault("kernel", "poisson")
        super().__init__(resolution, **kw)

    @property
    def label(self) -> str:
        return f"pcss_{self.resolution}_poisson"

    def install(self, view: TechniqueView) -> None:
        light = view.scene.light
        if light.kind != "spot" or light.radius <= 0:
            raise OptionError("PCSS needs an area light: a spot light with radius > 0")
        super().install(view)

    pcss = True


class MultiSampleAreaLight(ShadowMap):
    """Reference-quality soft shadows: ``samples`` shadow-casting spot lights spread over
    the area light's disk, one shadow map each, visibilities averaged.

    Parameters
    ----------
    samples : int
        Number of point lights (and shadow maps) over the light's area.
    """

    def __init__(self, samples: int = SHADOWS.area_samples, resolution: int = SHADOWS.area_resolution, **kw):
        if not 1 <= int(samples) <= SHADOWS.max_area_samples:
            raise OptionError(f"area light samples must be in 1..{SHADOWS.max_area_samples}, got {samples}")
        kw.setdefault("kernel", "1")
        super().__init__(resolution, **kw)
        self.samples = int(samples)

    @property
    def label(self) -> str:
        return f"multisample{self.samples}_{self.resolution}_{self.kernel}"

    def shadow_lights(self, light: Light) -> list:
        if light.kind != "spot" or light.radius <= 0:
            raise OptionError("a multi-sample area light needs a spot light with radius > 0")
        pts = light.disk_samples(self.samples)
        return [vtk_light(light, position=p, intensity=light.intensity / self.samples) for p in pts]


# --------------------------------------------------------------------------- the view


class ShadowView:
    """An off-screen window that draws a scene with one shadow technique.

    Parameters
    ----------
    scene : ShadowScene
    technique : ShadowTechnique
        Owned by this view from now on (it holds per-window GPU state).
    size : (width, height) int, pixels
        Size of the view (the tile, when ``tile`` is given).
    tile : (x0, y0, window_width, window_height) int, optional
        Draw the view as one tile of a larger window: its lower-left corner at pixel
        (x0, y0) of a window_width x window_height window (tiled layouts, side-by-side
        views). The rest of the window is drawn by a plain background renderer.
    """

    def __init__(self, scene: ShadowScene, technique: ShadowTechnique, size: tuple[int, int] = (512, 512),
                 tile: tuple[int, int, int, int] | None = None):
        self.scene = scene
        self.technique = technique
        self.size = (int(size[0]), int(size[1]))
        x0, y0, ww, wh = tile if tile is not None else (0, 0, *self.size)
        if x0 < 0 or y0 < 0 or x0 + self.size[0] > ww or y0 + self.size[1] > wh:
            raise OptionError(f"tile {tile} does not fit a {self.size} view inside its window")
        self.origin = (int(x0), int(y0))
        self.window = _vtk.vtkRenderWindow()
        self.window.SetOffScreenRendering(1)
        self.window.SetMultiSamples(0)  # the masks are compared pixel by pixel: no blending
        self.window.SetSize(int(ww), int(wh))
        if technique.needs_stencil:
            self.window.SetStencilCapable(True)
        self.renderer = _vtk.vtkRenderer()
        self.renderer.SetBackground(0.0, 0.0, 0.0)
        self.renderer.SetAutomaticLightCreation(False)
        self.renderer.SetViewport(x0 / ww, y0 / wh, (x0 + self.size[0]) / ww, (y0 + self.size[1]) / wh)
        if tile is not None:
            # Another tile of the window, so the view really shares it with others.
            other = _vtk.vtkRenderer()
            other.SetBackground(0.3, 0.3, 0.3)
            self._other = other
            self.window.AddRenderer(other)
        self.window.AddRenderer(self.renderer)
        self.actors = [scene_actor(sm) for sm in scene.meshes]
        for a in self.actors:
            self.renderer.AddActor(a)
        self.set_camera(scene.camera)
        technique.install(self)
        self.frames = 0

    @property
    def renderers(self) -> list:
        """Every renderer of the window (layered ones included), bottom first."""
        rens = self.window.GetRenderers()
        return [rens.GetItemAsObject(i) for i in range(rens.GetNumberOfItems())]

    def set_camera(self, camera: Camera) -> None:
        self.scene = self.scene.with_camera(camera)
        camera.apply(self.renderer.GetActiveCamera())

    def move_light(self, light: Light) -> None:
        """Move the scene's light (same kind and radius expected)."""
        self.scene = self.scene.with_light(light)
        self.technique.move_light(self, light)

    def render(self, mode: str = "lit") -> np.ndarray:
        """Render one frame; returns the image, (height, width, 4) uint8, row 0 at the top."""
        if mode not in ("lit", "mask"):
            raise OptionError(f"render mode must be 'lit' or 'mask', got {mode!r}")
        self.technique.before_render(self, mode)
        self.window.Render()
        self.technique.after_render(self)
        self.frames += 1
        return self.read_pixels()

    def read_pixels(self) -> np.ndarray:
        """The view's pixels of the last frame, (height, width, 4) uint8, row 0 at the top."""
        return read_buffer(self.window, alpha=True, region=(*self.origin, *self.size))

    def mask(self) -> tuple[np.ndarray, np.ndarray]:
        """Render the visibility mask.

        Returns
        -------
        visibility : (h, w) float in [0, 1]
            Light reaching the visible point (8-bit quantized).
        covered : (h, w) bool
        """
        img = self.render("mask")
        return img[..., 0] / 255.0, img[..., 1] > 127

    def frame_time(self, repeats: int = 5, *, warmup: int = 1, camera_step: float = 0.0) -> float:
        """Median seconds per lit frame (each waits for the GPU: the pixels are read).

        ``camera_step`` orbits the camera by that many degrees between frames, as an
        interactive view would (the shadow map stays cached).
        """
        for _ in range(warmup):
            self.render("lit")
        times = []
        cam0 = self.scene.camera
        for i in range(repeats):
            if camera_step:
                self.set_camera(cam0.orbit(camera_step * (i + 1)))
            t0 = time.perf_counter()
            self.render("lit")
            times.append(time.perf_counter() - t0)
        if camera_step:
            self.set_camera(cam0)
        return float(np.median(times))

    def close(self) -> None:
        self.window.Finalize()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
