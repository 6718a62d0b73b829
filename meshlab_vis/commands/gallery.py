"""``meshlab-vis gallery [--out DIR]``: every surface-detail material beside its reference.

Writes, into DIR (atomically, through :func:`meshlab_vis.io.output.staged_output`):

* one sheet per comparison: ``normal_map.png`` (flat LOD | LOD + normal map | original),
  ``bump.png`` (no bump | bump (a) | bump (b) | normal map, tiled bricks),
  ``parallax.png`` (normal map | parallax | parallax occlusion | true displaced geometry,
  one row per view angle), ``displacement.png`` (coarse | dense vertex displacement |
  true geometry), ``specular.png``, ``light_map.png``, ``alpha.png`` (the bush on one
  quad | two quads at 90 degrees | the same from above, with shadow-map shadows);
* each panel alone as ``views/<comparison>/<panel>.png`` (same size and camera within a
  comparison; parallax panels are ``<technique>_<angle>.png``);
* ``gallery.json``: each panel's material parameters, frame time and FLIP error against
  its comparison's reference (per view angle 0/30/60/75 for parallax), and the goals;
* ``gallery.html``.

The CLI wires :func:`add_arguments` and :func:`run` in as the ``gallery`` command.
"""

from __future__ import annotations

import argparse
import dataclasses
import html
import sys
import time
from pathlib import Path

import numpy as np

from data_gen.scenes import icosphere
from data_gen.textures import (
    bricks,
    bush,
    crossed_quads,
    height_gradient,
    height_normals,
    relief_mesh,
    specular_mask,
    stones,
    tile_plane,
)
from meshlab_vis.analysis.image_metrics import flip
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.defaults import MATERIALS, OUT
from meshlab_vis.errors import OptionError
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.io.images import write_png_atomic
from meshlab_vis.io.output import staged_output, write_json
from meshlab_vis.progress import Progress
from meshlab_vis.render import materials as M
from meshlab_vis.render.offscreen import render_view
from meshlab_vis.render.light import key_light
from meshlab_vis.render.scene import make_actor
from meshlab_vis.render.shadow_scene import Camera
from meshlab_vis.render.shadows import ShadowMap
from meshlab_vis.report.figures import labelled_row

#: Panels of each comparison, in sheet order; the parallax ones repeat per view angle.
PANELS = {
    "normal_map": ("flat", "normal_map", "original"),
    "bump": ("no_bump", "bump_offsets", "bump_height", "normal_map"),
    "parallax": ("normal", "parallax", "pom", "reference"),
    "displacement": ("coarse", "dense", "reference"),
    "specular": ("uniform", "specular_map", "mask"),
    "light_map": ("no_shadows", "light_map", "shadow_map", "texture"),
    "alpha": ("one_quad", "two_quads", "from_above"),
}
#: The reference panel each comparison's errors are measured against.
REFERENCE = {"normal_map": "original", "bump": "reference", "parallax": "reference", "displacement": "reference",
             "light_map": "shadow_map"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``meshlab-vis gallery``."""
    parser.add_argument("--out", default=OUT.gallery, help=f"output directory (default: {OUT.gallery})")
    parser.add_argument("--size", type=int, default=None,
                        help=f"panel side in pixels (default: {MATERIALS.gallery_size}, --quick: "
                             f"{MATERIALS.gallery_quick_size})")
    parser.add_argument("--quick", action="store_true", help="small panels and coarse references (tests, smoke runs)")


def output_names(angles=MATERIALS.view_angles) -> list[str]:
    """Every file the gallery writes, relative to DIR."""
    names = [f"{c}.png" for c in PANELS] + ["gallery.json", "gallery.html"]
    for comparison, panels in PANELS.items():
        if comparison == "parallax":
            names += [f"views/parallax/{p}_{int(a)}.png" for a in angles for p in panels]
        else:
            names += [f"views/{comparison}/{p}.png" for p in panels]
    return names


# --------------------------------------------------------------------------- scene helpers


def _camera_at(angle_deg: float, distance: float, target=(0.0, 0.0, 0.0), view_angle: float = 30.0):
    """A camera ``angle_deg`` from the +z normal of the z = 0 plane, tilted towards -y."""
    a = np.radians(angle_deg)
    t = np.asarray(target, float)
    return Camera(position=tuple(t + distance * np.array([0.0, -np.sin(a), np.cos(a)])), focal_point=tuple(t),
                  view_up=(0.0, 1.0, 0.0), view_angle=view_angle)


def _params(material) -> dict:
    """A material's knobs for the JSON (arrays by shape only)."""
    out = {"material": type(material).__name__}
    for f in dataclasses.fields(material):
        value = getattr(material, f.name)
        if isinstance(value, np.ndarray):
            out[f.name] = f"array{list(value.shape)}"
        elif dataclasses.is_dataclass(value):
            out[f.name] = dataclasses.asdict(value)
        else:
            out[f.name] = value
    return out


class _Sheet:
    """The rendered panels of one comparison and their numbers."""

    def __init__(self, name: str):
        self.name = name
        self.images: dict[str, np.ndarray] = {}
        self.masks: dict[str, np.ndarray] = {}
        self.records: dict[str, dict] = {}

    def render(self, panel: str, items, camera, light, *, size: int, shadows=False, repeats: int = 1):
        """Render ``items`` [(mesh, material), ...]; the first material is the one recorded."""
        view = render_view([make_actor(m, mat) for m, mat in items], camera, light, size=size, shadows=shadows,
                           repeats=repeats, budget_s=0.5)
        self.images[panel], self.masks[panel] = view.image, view.mask
        self.records[panel] = {"parameters": _params(items[0][1]), "frame_time_s": view.frame_time_s,
                               "triangles": int(sum(m.n_faces for m, _ in items)),
                               "shadows": shadows if isinstance(shadows, bool) else getattr(shadows, "label", "custom")}
        return view

    def add_image(self, panel: str, image: np.ndarray, note: str) -> None:
        self.images[panel] = image
        self.records[panel] = {"image_of": note}

    def measure(self, reference: str) -> None:
        """FLIP of every rendered panel against ``reference`` over both views' pixels."""
        ref, ref_mask = self.images[reference], self.masks[reference]
        for panel, mask in self.masks.items():
            if panel != reference:
                self.records[panel]["flip"] = flip(ref, self.images[panel], ref_mask | mask)


def _texture_image(texels: np.ndarray, size: int) -> np.ndarray:
    """A map (v up) as a square RGB picture of side ``size`` (nearest scaling)."""
    t = np.flipud(np.asarray(texels, float))
    if t.ndim == 2:
        t = np.repeat(t[..., None], 3, axis=2)
    idx = (np.arange(size) * t.shape[0] / size).astype(int)
    return np.round(t[idx][:, idx] * 255).astype(np.uint8)


# --------------------------------------------------------------------------- comparisons


def _normal_map_sheet(size: int, grid: int, res: int) -> _Sheet:
    depth = 0.1
    h = stones(res)
    lod = compute_tangents(tile_plane(16))  # 512 triangles
    light = key_light(position=(-1.5, 1.5, 2.5), focal_point=(0.0, 0.0, 0.0), cone_angle=45.0)
    cam = _camera_at(30.0, 3.2)
    sheet = _Sheet("normal_map")
    sheet.render("flat", [(lod, M.PhongMaterial())], cam, light, size=size)
    sheet.render("normal_map", [(lod, M.NormalMapMaterial(encode_normals(height_normals(h, depth, 2.0))))], cam, light,
                 size=size)
    sheet.render("original", [(relief_mesh(h, depth, n=grid), M.PhongMaterial())], cam, light, size=size)
    sheet.measure("original")
    return sheet


def _bump_sheet(size: int, grid: int, res: int) -> _Sheet:
    tiles, depth = 4, 0.03
    wpu = 2.0 / tiles  # world length of one repeat of the map
    h, _ = bricks(res)
    mesh = compute_tangents(tile_plane(16))
    light = key_light(position=(-1.8, 1.2, 2.2), focal_point=(0.0, 0.0, 0.0), cone_angle=50.0)
    cam = _camera_at(30.0, 3.2)
    offsets = -height_gradient(h) * (depth / wpu)  # (bu, bv) per texel
    scale = float(np.abs(offsets).max()) or 1.0
    sheet = _Sheet("bump")
    sheet.render("no_bump", [(mesh, M.PhongMaterial())], cam, light, size=size)
    sheet.render("bump_offsets", [(mesh, M.BumpOffsetMaterial(offsets / scale, scale=scale, tiles=tiles))], cam, light,
                 size=size)
    sheet.render("bump_height", [(mesh, M.HeightBumpMaterial(h, depth, 2.0, tiles=tiles))], cam, light, size=size)
    sheet.render("normal_map", [(mesh, M.NormalMapMaterial(encode_normals(height_normals(h, depth, wpu)), tiles=tiles))],
                 cam, light, size=size)
    # Not a panel of the sheet: the true bricks, for the numbers.
    sheet.render("reference", [(relief_mesh(h, depth, n=grid, tiles=tiles), M.PhongMaterial())], cam, light, size=size)
    sheet.measure("reference")
    return sheet


def _parallax_sheets(size: int, grid: int, res: int, angles, progress: Progress) -> dict:
    tiles, depth = MATERIALS.brick_tiles, MATERIALS.brick_depth
    wpu = 2.0 / tiles
    h, albedo = bricks(res)
    nm = encode_normals(height_normals(h, depth, wpu))
    plane = compute_tangents(tile_plane(1))
    reference = relief_mesh(h, depth, n=grid, tiles=tiles)
    light = key_light(position=(-1.2, 1.6, 2.4), focal_point=(0.0, 0.0, 0.0), cone_angle=45.0)
    # No shadow pass here: the reference's bricks would shadow each other, which no
    # technique but relief mapping's self-shadowing reproduces (shown in the gallery's
    # relief panel of the HTML page instead of skewing the numbers).
    panels = {
        "normal": (plane, M.NormalMapMaterial(nm, tiles=tiles, albedo=albedo)),
        "parallax": (plane, M.ParallaxMaterial(h, nm, depth, 2.0, tiles=tiles, albedo=albedo)),
        "pom": (plane, M.ReliefMaterial(h, nm, depth, 2.0, tiles=tiles, albedo=albedo, self_shadow=False)),
        "reference": (reference, M.AlbedoMaterial(albedo, tiles=tiles)),
    }
    sheets = {}
    for angle in angles:
        progress.update(len(sheets) / len(angles), f"parallax at {angle:g} degrees")
        sheet = _Sheet(f"parallax_{int(angle)}")
        cam = _camera_at(angle, 2.4)
        for name, (mesh, mat) in panels.items():
            sheet.render(name, [(mesh, mat)], cam, light, size=size)
        sheet.measure("reference")
        sheets[angle] = sheet
    return sheets


def _displacement_sheet(size: int, grid: int, res: int) -> _Sheet:
    depth = 0.15
    h = stones(res)
    light = key_light(position=(-1.5, 1.5, 2.5), focal_point=(0.0, 0.0, 0.0), cone_angle=45.0)
    cam = _camera_at(50.0, 3.0)
    sheet = _Sheet("displacement")
    for panel, n in (("coarse", 8), ("dense", max(64, grid // 2))):
        mesh = compute_tangents(tile_plane(n))
        sheet.render(panel, [(mesh, M.DisplacementMaterial(h, depth, midlevel=1.0, world_per_uv=2.0))], cam, light,
                     size=size)
    sheet.render("reference", [(relief_mesh(h, depth, n=grid), M.PhongMaterial())], cam, light, size=size)
    sheet.measure("reference")
    return sheet


def _specular_sheet(size: int, res: int) -> _Sheet:
    mask = specular_mask(res)
    _, albedo = bricks(res)
    shiny = M.Surface(specular=0.9, specular_power=40.0)
    mesh = tile_plane(8)
    # Light mirrored about the plane's normal from the camera: a broad highlight mid-plane.
    light = key_light(position=(0.0, 2.0, 2.2), focal_point=(0.0, 0.0, 0.0), cone_angle=50.0)
    cam = _camera_at(40.0, 3.0)
    sheet = _Sheet("specular")
    sheet.render("uniform", [(mesh, M.AlbedoMaterial(albedo, surface=shiny))], cam, light, size=size)
    sheet.render("specular_map", [(mesh, M.SpecularMapMaterial(mask, surface=shiny, albedo=albedo))], cam, light,
                 size=size)
    sheet.add_image("mask", _texture_image(mask, size), "the specular mask (white = specular)")
    return sheet


def sphere_light_map(res: int, center, radius: float, lamp, *, ambient: float, diffuse: float,
                     fill: float) -> np.ndarray:
    """A baked light map of the plane z = 0 over [-1, 1]^2 (uv = (x, y) mapped to [0, 1]^2)
    under a point light ``lamp`` (3,) with a sphere (center (3,), radius) in between:
    per texel the ratio of its shaded brightness with the sphere's shadow to that without,
    (res, res, 3) in [0, 1] (ambient and the camera fill approximated as unshadowed)."""
    t = (np.arange(res) + 0.5) / res * 2.0 - 1.0
    x, y = np.meshgrid(t, t, indexing="xy")
    p = np.stack([x, y, np.zeros_like(x)], axis=-1).reshape(-1, 3)
    d = np.asarray(lamp, float) - p
    dist = np.linalg.norm(d, axis=1)
    d /= dist[:, None]
    # Ray-sphere: |p + s d - c|^2 = r^2 has a root with 0 < s < dist where light is blocked.
    oc = p - np.asarray(center, float)
    b = np.sum(oc * d, axis=1)
    disc = b * b - (np.sum(oc * oc, axis=1) - radius**2)
    s = -b - np.sqrt(np.maximum(disc, 0.0))
    blocked = (disc > 0) & (s > 0) & (s < dist)
    cos = np.clip(d[:, 2], 0.0, 1.0)
    lit = ambient + diffuse * (fill + cos)
    value = (ambient + diffuse * (fill + cos * ~blocked)) / lit
    return np.repeat(value.reshape(res, res, 1), 3, axis=2)


def _light_map_sheet(size: int, res: int) -> _Sheet:
    center, radius = (0.2, 0.1, 0.45), 0.3
    lamp = (-1.0, 0.8, 3.0)
    light = key_light(position=lamp, focal_point=(0.0, 0.0, 0.0), cone_angle=40.0)
    surface = M.Surface(color=(0.8, 0.8, 0.78), specular=0.0)
    lm = sphere_light_map(res, center, radius, lamp, ambient=surface.ambient, diffuse=surface.diffuse,
                          fill=light.fill * 0.8)
    plane = tile_plane(8)
    ball = icosphere(4, radius, center)
    ball = ball.replace(N=(ball.V - np.asarray(center)) / radius)
    cam = _camera_at(35.0, 3.4)
    sheet = _Sheet("light_map")
    sheet.render("no_shadows", [(plane, M.PhongMaterial(surface)), (ball, M.PhongMaterial())], cam, light, size=size)
    sheet.render("light_map", [(plane, M.LightMapMaterial(lm, surface=surface)), (ball, M.PhongMaterial())], cam, light,
                 size=size)
    sheet.render("shadow_map", [(plane, M.PhongMaterial(surface)), (ball, M.PhongMaterial())], cam, light, size=size,
                 shadows=ShadowMap())
    sheet.add_image("texture", _texture_image(lm, size), "the baked light map")
    sheet.measure("shadow_map")
    return sheet


def _alpha_sheet(size: int, res: int) -> _Sheet:
    alpha, albedo = bush(res)
    leaves = M.AlphaMapMaterial(alpha, albedo=albedo, surface=M.Surface(color=(1.0, 1.0, 1.0), specular=0.05))
    ground = tile_plane(4, half=1.6)
    ground_mat = M.PhongMaterial(M.Surface(color=(0.75, 0.72, 0.62), specular=0.0))
    crossed = crossed_quads(0.6)
    single = crossed.replace(F=crossed.F[:2], FUV=crossed.FUV[:2])
    light = key_light(position=(1.8, -1.2, 3.2), focal_point=(0.0, 0.0, 0.3), cone_angle=40.0)
    side = Camera(position=(0.6, -3.6, 1.6), focal_point=(0.0, 0.0, 0.55), view_up=(0.0, 0.0, 1.0))
    above = Camera(position=(0.0, -0.6, 4.2), focal_point=(0.0, 0.0, 0.4), view_up=(0.0, 1.0, 0.0))
    sheet = _Sheet("alpha")
    for panel, mesh, cam in (("one_quad", single, side), ("two_quads", crossed, side), ("from_above", crossed, above)):
        sheet.render(panel, [(mesh, leaves), (ground, ground_mat)], cam, light, size=size, shadows=ShadowMap(2048, "3x3"))
    return sheet


# --------------------------------------------------------------------------- the report


def _caption(record: dict) -> str:
    parts = []
    if "flip" in record:
        parts.append(f"FLIP {record['flip']:.3f}")
    if record.get("frame_time_s") is not None and np.isfinite(record.get("frame_time_s", np.nan)):
        parts.append(f"{record['frame_time_s'] * 1000:.0f} ms")
    return "   ".join(parts) or record.get("image_of", "")


def _sheet_image(sheet: _Sheet, panels) -> np.ndarray:
    return labelled_row([sheet.images[p] for p in panels], [p.replace("_", " ") for p in panels],
                        [_caption(sheet.records[p]) for p in panels])


def goals(parallax: dict) -> dict:
    """The issue's image-error goal at the grazing angle (60 degrees), from the numbers."""
    at = parallax.get(60.0) or parallax[max(parallax)]
    n, p, o = (at.records[k]["flip"] for k in ("normal", "parallax", "pom"))
    return {
        "pom_flip_at_most_half_of_normal_map_at_60": {"value": o / n, "met": o <= 0.5 * n},
        "parallax_between_pom_and_normal_map_at_60": {"value": [o, p, n], "met": o <= p <= n},
    }


def _html(report: dict) -> str:
    rows = []
    for comparison, panels in report["comparisons"].items():
        for panel, rec in panels.items():
            flip = rec.get("flip")
            ft = rec.get("frame_time_s")
            rows.append(f"<tr><td>{html.escape(comparison)}</td><td>{html.escape(panel)}</td>"
                        f"<td>{'' if flip is None else f'{flip:.4f}'}</td>"
                        f"<td>{'' if ft is None or not np.isfinite(ft) else f'{ft * 1000:.1f}'}</td></tr>")
    angle_rows = "".join(
        f"<tr><td>{a}</td>" + "".join(f"<td>{v[k]:.4f}</td>" for k in ("normal", "parallax", "pom")) + "</tr>"
        for a, v in report["parallax_flip_by_angle"].items())
    goal_rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(str(v['value']))}</td>"
                        f"<td>{'met' if v['met'] else 'NOT MET'}</td></tr>" for k, v in report["goals"].items())
    images = "".join(f"<h2>{c}</h2><img src=\"{c}.png\" alt=\"{c}\">" for c in PANELS)
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>meshlab_vis material gallery</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1500px}} img{{max-width:100%}}
table{{border-collapse:collapse;margin:1em 0}} th,td{{border:1px solid #ccc;padding:4px 10px}}
th{{background:#f4f4f4}}</style></head><body>
<h1>Surface-detail materials</h1>
<p>Panels of a comparison share size ({report['size']} px), camera and light; errors are FLIP against the
comparison's reference over the pixels either view covers; frame times are medians of timed re-renders.</p>
<h2>Goals</h2><table><tr><th>goal</th><th>value</th><th>status</th></tr>{goal_rows}</table>
<h2>Parallax: FLIP against true displaced geometry per view angle (degrees from the normal)</h2>
<table><tr><th>angle</th><th>normal map</th><th>parallax</th><th>parallax occlusion</th></tr>{angle_rows}</table>
{images}
<h2>Every panel</h2><table><tr><th>comparison</th><th>panel</th><th>FLIP</th><th>frame (ms)</th></tr>{''.join(rows)}</table>
</body></html>
"""


def build_gallery(out: Path, *, quick: bool = False, size: int | None = None, progress: Progress | None = None) -> dict:
    """Render every comparison and write the gallery into ``out``; returns the JSON data."""
    progress = progress or Progress(stream=None)
    size = size or (MATERIALS.gallery_quick_size if quick else MATERIALS.gallery_size)
    if not 32 <= size <= 4096:
        raise OptionError(f"--size must be in 32..4096 pixels, got {size}")
    grid = MATERIALS.reference_quick_grid if quick else MATERIALS.reference_grid
    res = 128 if quick else MATERIALS.texture_res
    angles = MATERIALS.view_angles
    start = time.perf_counter()
    sheets: dict[str, _Sheet] = {}
    with progress.stage("normal map"):
        sheets["normal_map"] = _normal_map_sheet(size, grid, res)
    with progress.stage("bump"):
        sheets["bump"] = _bump_sheet(size, grid, res)
    with progress.stage("parallax"):
        parallax = _parallax_sheets(size, grid, res, angles, progress)
    with progress.stage("displacement"):
        sheets["displacement"] = _displacement_sheet(size, grid, res)
    with progress.stage("specular"):
        sheets["specular"] = _specular_sheet(size, res)
    with progress.stage("light map"):
        sheets["light_map"] = _light_map_sheet(size, res)
    with progress.stage("alpha"):
        sheets["alpha"] = _alpha_sheet(size, res)

    report = {
        "size": size, "quick": quick, "view_angles_deg": list(angles),
        "comparisons": {name: s.records for name, s in sheets.items()},
        "parallax": {str(int(a)): s.records for a, s in parallax.items()},
        "parallax_flip_by_angle": {str(int(a)): {k: s.records[k]["flip"] for k in ("normal", "parallax", "pom")}
                                   for a, s in parallax.items()},
        "goals": goals(parallax),
    }
    with progress.stage("write"), staged_output(out, output_names(angles)) as stage:
        for name, sheet in sheets.items():
            (stage / "views" / name).mkdir(parents=True, exist_ok=True)
            for panel in PANELS[name]:
                write_png_atomic(stage / "views" / name / f"{panel}.png", sheet.images[panel])
            write_png_atomic(stage / f"{name}.png", _sheet_image(sheet, PANELS[name]))
        (stage / "views" / "parallax").mkdir(parents=True, exist_ok=True)
        rows = []
        for angle, sheet in parallax.items():
            for panel in PANELS["parallax"]:
                write_png_atomic(stage / "views" / "parallax" / f"{panel}_{int(angle)}.png", sheet.images[panel])
            rows.append(labelled_row([sheet.images[p] for p in PANELS["parallax"]],
                                     [f"{p} at {angle:g} deg" for p in PANELS["parallax"]],
                                     [_caption(sheet.records[p]) for p in PANELS["parallax"]]))
        write_png_atomic(stage / "parallax.png", np.concatenate(rows, axis=0))
        report["wall_time_s"] = time.perf_counter() - start
        write_json(stage / "gallery.json", report)
        (stage / "gallery.html").write_text(_html(report), encoding="utf-8")
    return report


def run(args) -> int:
    """Entry point of ``meshlab-vis gallery``; returns the exit status."""
    progress = Progress(stream=sys.stderr)
    print(f"meshlab-vis gallery -> {args.out}", file=sys.stderr)
    # Errors propagate: the CLI prints MeshlabVisError as one line and exits non-zero.
    report = build_gallery(Path(args.out), quick=args.quick, size=args.size, progress=progress)
    for angle, errs in report["parallax_flip_by_angle"].items():
        print(f"parallax FLIP at {angle:>2s} deg: " + "  ".join(f"{k} {v:.4f}" for k, v in errs.items()), file=sys.stderr)
    for k, v in report["goals"].items():
        print(f"{k:48s} {'met' if v['met'] else 'NOT MET'}", file=sys.stderr)
    print(f"wrote {Path(args.out) / 'gallery.html'}", file=sys.stderr)
    return 0

