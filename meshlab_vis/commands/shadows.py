"""``meshlab-vis shadows [--out DIR]``: every shadow technique against ray-traced truth.

Writes, into DIR (atomically: a temporary sibling directory renamed at the end):

* ``shadows.json``: every number (misclassified fractions overall and in the edge band
  for each shadow-map resolution x PCF kernel x bias and both shadow-volume modes; soft
  shadow errors of PCSS and the multi-sample light against Monte Carlo; frame times and
  their ratios to no shadows; the shadow-map cache counter; analytic-scene checks);
* ``shadows.html`` with the pictures and plots;
* ``masks/reference.png`` and ``masks/<method>_<resolution>_<kernel>.png`` (white = lit,
  same camera), the binary masks behind the numbers;
* ``plots/*.png``, ``closeups/*.png``, ``images/*.png``.

The CLI module wires :func:`add_arguments` and :func:`run` in as the ``shadows`` command.
"""

from __future__ import annotations

import argparse
import html
import json
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from data_gen.scenes import (camera_in_shadow, sphere_area_light_scene, sphere_penumbra_image, square_occluder_scene,
                             square_shadow_mask, sweep_scene)
from meshlab_vis.analysis.shadow_reference import (area_light_visibility, edge_band, hard_shadow_mask, mask_error,
                                                   monte_carlo_error, surface_hits, visibility_error)
from meshlab_vis.defaults import OUT, SHADOWS
from meshlab_vis.io.output import staged_directory
from meshlab_vis.progress import Progress
from meshlab_vis.render.shadow_volumes import ShadowVolumes
from meshlab_vis.render.shadows import PCSS, MultiSampleAreaLight, NoShadows, ShadowMap, ShadowView


@dataclass(frozen=True)
class SweepPlan:
    """What the sweep renders (the full run or ``--quick``)."""

    size: int
    resolutions: tuple
    kernels: tuple
    #: (label, bias_constant world units, bias_slope): none -> acne, huge -> peter-panning.
    biases: tuple
    bias_resolution: int
    soft_size: int
    mc_samples: int
    area_samples: int
    area_resolution: int
    pcss_resolution: int
    frame_repeats: int
    analytic_size: int


FULL = SweepPlan(
    size=SHADOWS.view_size, resolutions=(64, 128, 256, 512, 1024, 2048, 4096),
    kernels=("1", "3x3", "5x5", "poisson"),
    biases=(("none", 0.0, 0.0), ("default", SHADOWS.bias_constant, SHADOWS.bias_slope), ("large", 0.06, 8.0)),
    bias_resolution=1024, soft_size=256, mc_samples=SHADOWS.mc_samples, area_samples=SHADOWS.area_samples,
    area_resolution=SHADOWS.area_resolution, pcss_resolution=2048, frame_repeats=5, analytic_size=256)

QUICK = SweepPlan(
    size=128, resolutions=(256, 1024), kernels=("1", "5x5"),
    biases=(("none", 0.0, 0.0), ("default", SHADOWS.bias_constant, SHADOWS.bias_slope)),
    bias_resolution=256, soft_size=64, mc_samples=64, area_samples=4, area_resolution=256,
    pcss_resolution=512, frame_repeats=2, analytic_size=96)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``meshlab-vis shadows``."""
    parser.add_argument("--out", default=OUT.shadows, help=f"output directory (default: {OUT.shadows})")
    parser.add_argument("--size", type=int, default=None,
                        help=f"hard-shadow image side in pixels (default: {FULL.size})")
    parser.add_argument("--quick", action="store_true", help="a small, fast sweep (tests, smoke runs)")


# --------------------------------------------------------------------------- small helpers


def _png(path: Path, img: np.ndarray) -> None:
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    if img.dtype != np.uint8:
        img = np.clip(np.rint(img * 255.0), 0, 255).astype(np.uint8)
    imageio.imwrite(path, img)


def _mask_png(lit: np.ndarray) -> np.ndarray:
    """White = lit, black = shadow or background."""
    return np.where(lit, 255, 0).astype(np.uint8)


def _closeup(img: np.ndarray, centre: tuple[int, int], half: int, zoom: int) -> np.ndarray:
    r, c = centre
    h, w = img.shape[:2]
    r0 = int(np.clip(r - half, 0, max(h - 2 * half, 0)))
    c0 = int(np.clip(c - half, 0, max(w - 2 * half, 0)))
    crop = img[r0:r0 + 2 * half, c0:c0 + 2 * half]
    return np.repeat(np.repeat(crop, zoom, axis=0), zoom, axis=1)


def _edge_centre(edge: np.ndarray, half: int) -> tuple[int, int]:
    """The pixel with most shadow-edge pixels in a (2 half)^2 window around it."""
    from scipy.ndimage import uniform_filter

    density = uniform_filter(edge.astype(np.float32), size=2 * half + 1, mode="constant")
    r, c = np.unravel_index(int(np.argmax(density)), edge.shape)
    return int(r), int(c)


def _plot_error_vs_resolution(path: Path, hard: list, kernels, volumes: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, key, title in ((axes[0], "overall", "all pixels"), (axes[1], "edge", "edge band")):
        for k in kernels:
            rows = sorted((r for r in hard if r["kernel"] == k and r["bias"] == "default"), key=lambda r: r["resolution"])
            ax.plot([r["resolution"] for r in rows], [100 * r[key] for r in rows], marker="o", label=f"PCF {k}")
        for mode, v in volumes.items():
            ax.axhline(100 * v[key], linestyle="--", color="k" if mode == "zfail" else "0.5", label=f"volumes {mode}")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("shadow map resolution (texels)")
        ax.set_ylabel("misclassified pixels (%)")
        ax.set_title(f"Hard shadows vs ray-traced mask: {title}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_soft(path: Path, soft: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    names = [k for k in soft if k != "monte_carlo"]
    fig, ax = plt.subplots(figsize=(6, 3.5), constrained_layout=True)
    x = np.arange(len(names))
    ax.bar(x - 0.2, [soft[n]["error"]["mae"] for n in names], 0.4, label="all pixels")
    ax.bar(x + 0.2, [soft[n]["error"]["mae_penumbra"] for n in names], 0.4, label="penumbra")
    ax.set_xticks(x, names)
    ax.set_ylabel("mean |visibility error|")
    ax.set_title("Soft shadows vs Monte Carlo")
    ax.legend()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------- the sweep


def _hard_sweep(plan: SweepPlan, out: Path, progress: Progress, size: int) -> dict:
    scene = sweep_scene("directional")
    wh = (size, size)
    with progress.stage("reference", f"ray-traced hard-shadow mask {size}x{size}"):
        ref, ref_cov = hard_shadow_mask(scene, wh)
        _png(out / "masks" / "reference.png", _mask_png(ref))
    hard, lit_images = [], {}
    n_runs = len(plan.resolutions) * len(plan.kernels) + len(plan.biases) * len(plan.kernels)
    with progress.stage("shadow maps", f"{n_runs} masks (resolution x kernel x bias)"):
        view = ShadowView(scene, ShadowMap(plan.resolutions[0], plan.kernels[0]), wh)
        tech = view.technique
        runs = [(r, k, "default", SHADOWS.bias_constant, SHADOWS.bias_slope) for r in plan.resolutions for k in plan.kernels]
        runs += [(plan.bias_resolution, k, name, c, s) for name, c, s in plan.biases if name != "default" for k in plan.kernels]
        for i, (res, kernel, bias_name, c, s) in enumerate(runs):
            progress.update(i / len(runs), f"{res} {kernel} {bias_name}")
            tech.set_resolution(res, view)
            tech.configure(view, kernel=kernel, bias_constant=c, bias_slope=s)
            vis, cov = view.mask()
            lit = vis > 0.5
            err = mask_error(lit, cov, ref, ref_cov, band=SHADOWS.edge_band)
            method = "shadowmap" if bias_name == "default" else f"shadowmap-bias-{bias_name}"
            name = f"{method}_{res}_{kernel}"
            _png(out / "masks" / f"{name}.png", _mask_png(lit))
            hard.append({"method": method, "resolution": res, "kernel": kernel, "bias": bias_name,
                         "bias_constant": c, "bias_slope": s, "mask": f"masks/{name}.png", **err.as_dict()})
            if kernel == "1" and bias_name == "default" and res in (plan.resolutions[2 if len(plan.resolutions) > 2 else 0],
                                                                    plan.resolutions[-1]):
                lit_images[res] = view.render("lit")[..., :3]
            if kernel == "1" and (bias_name != "default" or res == plan.bias_resolution):
                lit_images[f"bias-{bias_name}"] = view.render("lit")[..., :3]
        view.close()
    volumes = {}
    with progress.stage("volumes", "stencil shadow volumes, z-pass and z-fail"):
        for mode in ("zpass", "zfail"):
            with ShadowView(scene, ShadowVolumes(mode), wh) as v:
                vis, cov = v.mask()
                lit = vis > 0.5
                err = mask_error(lit, cov, ref, ref_cov, band=SHADOWS.edge_band)
                name = f"volumes-{mode}_{size}_none"
                _png(out / "masks" / f"{name}.png", _mask_png(lit))
                volumes[mode] = {"method": f"volumes-{mode}", "mask": f"masks/{name}.png", **err.as_dict()}
                if mode == "zfail":
                    lit_images["volumes"] = v.render("lit")[..., :3]
    # Close-ups of the densest shadow edge at low and high resolution.
    half, zoom = max(8, size // 10), 4
    centre = _edge_centre(edge_band(ref, ref_cov, 0), half)
    closeups = {}
    for key, img in lit_images.items():
        if isinstance(key, int):
            p = f"closeups/shadowmap_{key}_1.png"
            _png(out / p, _closeup(img, centre, half, zoom))
            closeups[f"shadow map {key}, 1 tap"] = p
    if "volumes" in lit_images:
        _png(out / "closeups" / "volumes-zfail.png", _closeup(lit_images["volumes"], centre, half, zoom))
        closeups["shadow volumes z-fail"] = "closeups/volumes-zfail.png"
    _png(out / "closeups" / "reference.png", _closeup(_mask_png(ref), centre, half, zoom))
    closeups["ray-traced mask"] = "closeups/reference.png"
    images = {}
    for key, img in lit_images.items():
        if isinstance(key, str) and key.startswith("bias-"):
            images[f"bias {key[5:]} ({plan.bias_resolution}, 1 tap)"] = f"images/shadowmap_{key}.png"
            _png(out / "images" / f"shadowmap_{key}.png", img)
    _plot_error_vs_resolution(out / "plots" / "error_vs_resolution.png", hard, plan.kernels, volumes)
    inside = _zfail_inside(plan)
    return {"scene": "sweep", "size": [size, size], "edge_band_px": SHADOWS.edge_band, "shadow_maps": hard,
            "volumes": volumes, "volumes_camera_in_shadow": inside, "closeups": closeups, "images": images,
            "plot": "plots/error_vs_resolution.png"}


def _zfail_inside(plan: SweepPlan) -> dict:
    """Both volume modes with the eye inside the square's shadow volume."""
    scene = camera_in_shadow(square_occluder_scene())
    wh = (plan.analytic_size, plan.analytic_size)
    ref, ref_cov = hard_shadow_mask(scene, wh)
    out = {}
    for mode in ("zpass", "zfail"):
        with ShadowView(scene, ShadowVolumes(mode), wh) as v:
            vis, cov = v.mask()
        out[mode] = mask_error(vis > 0.5, cov, ref, ref_cov, band=SHADOWS.edge_band).as_dict()
    return out


def _soft_sweep(plan: SweepPlan, out: Path, progress: Progress) -> dict:
    scene = sweep_scene("spot", area_radius=SHADOWS.area_radius)
    wh = (plan.soft_size, plan.soft_size)
    with progress.stage("monte carlo", f"{plan.mc_samples} rays/pixel, {wh[0]}x{wh[1]}"):
        hits = surface_hits(scene, wh)
        mc, cov = area_light_visibility(scene, wh, samples=plan.mc_samples, hits=hits, progress=progress)
        mc2, _ = area_light_visibility(scene, wh, samples=plan.mc_samples, seed=1, hits=hits)
        mc_err = monte_carlo_error(mc, mc2, cov)
        _png(out / "soft" / "reference.png", mc)
    soft = {"monte_carlo": {"samples": plan.mc_samples, "own_error": mc_err, "image": "soft/reference.png"}}
    with progress.stage("soft shadows", "PCSS and multi-sample area light"):
        for name, tech in (("pcss", PCSS(plan.pcss_resolution)),
                           ("multisample", MultiSampleAreaLight(plan.area_samples, plan.area_resolution)),
                           ("hard (point light)", ShadowMap(plan.pcss_resolution, "1"))):
            with ShadowView(scene, tech, wh) as v:
                vis, vcov = v.mask()
                lit = v.render("lit")[..., :3]
                ft = v.frame_time(max(2, plan.frame_repeats // 2))
            key = name.split(" ")[0]
            _png(out / "soft" / f"{key}.png", vis)
            _png(out / "soft" / f"{key}_lit.png", lit)
            soft[name] = {"label": tech.label, "error": visibility_error(vis, vcov, mc, cov), "frame_time_s": ft,
                          "image": f"soft/{key}.png", "lit": f"soft/{key}_lit.png"}
    _plot_soft(out / "plots" / "soft_error.png", soft)
    return {"scene": "sweep (spot area light)", "light_radius": SHADOWS.area_radius, "size": list(wh), **soft,
            "plot": "plots/soft_error.png"}


def _frame_times(plan: SweepPlan, progress: Progress, size: int) -> dict:
    """Lit frames with the camera orbiting (shadow maps stay cached), ratio to none."""
    techniques = [("none", lambda: NoShadows(), "spot"),
                  ("shadowmap 2048 5x5", lambda: ShadowMap(2048, "5x5"), "spot"),
                  ("shadowmap 2048 poisson", lambda: ShadowMap(2048, "poisson"), "spot"),
                  ("pcss 2048", lambda: PCSS(2048), "area"),
                  (f"multisample {plan.area_samples}", lambda: MultiSampleAreaLight(plan.area_samples, plan.area_resolution), "area"),
                  ("volumes zpass", lambda: ShadowVolumes("zpass"), "spot"),
                  ("volumes zfail", lambda: ShadowVolumes("zfail"), "spot")]
    wh = (size, size)
    out = {}
    with progress.stage("frame time", f"{len(techniques)} techniques, {size}x{size}, camera orbiting"):
        for name, make, light in techniques:
            scene = sweep_scene("spot", area_radius=SHADOWS.area_radius if light == "area" else 0.0)
            with ShadowView(scene, make(), wh) as v:
                t = v.frame_time(plan.frame_repeats, camera_step=3.0)
                out[name] = {"seconds": t, "bakes": getattr(v.technique, "bakes", None), "frames": v.frames}
    base = out["none"]["seconds"]
    for v in out.values():
        v["ratio_to_none"] = v["seconds"] / base
    return out


def _cache_check(size: int) -> dict:
    """The shadow-map cache counter: camera moves alone never re-bake."""
    scene = sweep_scene()
    with ShadowView(scene, ShadowMap(1024, "1"), (size, size)) as v:
        v.render()
        after_first = v.technique.bakes
        for i in range(5):
            v.set_camera(scene.camera.orbit(10.0 * (i + 1)))
            v.render()
        after_camera = v.technique.bakes
        v.move_light(replace(scene.light, position=tuple(np.add(scene.light.position, (0.1, 0.0, 0.0)))))
        v.render()
        after_light = v.technique.bakes
    return {"after_first_frame": after_first, "after_5_camera_moves": after_camera, "after_light_move": after_light}


def _analytic(plan: SweepPlan, progress: Progress) -> dict:
    """The analytic scenes: ray tracer and techniques against closed-form shadows."""
    n = plan.analytic_size
    wh = (n, n)
    res = {}
    with progress.stage("analytic", "square occluder (parallelogram) and sphere penumbra"):
        sq = square_occluder_scene()
        exact, ground = square_shadow_mask(sq, wh)
        ref, ref_cov = hard_shadow_mask(sq, wh)
        res["square_raytraced"] = mask_error(ref & ground, ground, exact & ground, ground).as_dict()
        for name, tech in (("square_shadowmap_2048_5x5", ShadowMap(2048, "5x5")), ("square_volumes_zfail", ShadowVolumes("zfail"))):
            with ShadowView(sq, tech, wh) as v:
                vis, cov = v.mask()
            g = ground & cov
            res[name] = mask_error((vis > 0.5) & g, g, exact & g, g).as_dict()
        sp = sphere_area_light_scene()
        hits, g, truth = sphere_penumbra_image(sp, wh)
        mc, _ = area_light_visibility(sp, wh, samples=plan.mc_samples, hits=hits)
        res["sphere_monte_carlo"] = visibility_error(mc, g, truth, g)
        for name, tech in (("sphere_pcss", PCSS(plan.pcss_resolution)),
                           ("sphere_multisample", MultiSampleAreaLight(plan.area_samples, plan.area_resolution))):
            with ShadowView(sp, tech, wh) as v:
                vis, cov = v.mask()
            res[name] = visibility_error(vis, g & cov, truth, g & cov)
    return res


# --------------------------------------------------------------------------- report files


def _goals(hard: dict, soft: dict, plan: SweepPlan) -> dict:
    sm = [r for r in hard["shadow_maps"] if r["bias"] == "default"]
    at2048 = [r for r in sm if r["resolution"] == 2048 and r["kernel"] == "5x5"]
    curve = [r["overall"] for r in sorted((r for r in sm if r["kernel"] == "5x5" and 256 <= r["resolution"] <= 4096),
                                          key=lambda r: r["resolution"])]
    vol = max(v["overall"] for v in hard["volumes"].values())
    inside = hard["volumes_camera_in_shadow"]["zfail"]["overall"]
    g = {
        "volumes_max_misclassified": {"value": vol, "limit": 0.002, "met": vol <= 0.002},
        "zfail_camera_in_shadow": {"value": inside, "limit": 0.002, "met": inside <= 0.002},
        "pcss_mae": {"value": soft["pcss"]["error"]["mae"], "limit": 0.05, "met": soft["pcss"]["error"]["mae"] <= 0.05},
        "multisample_mae": {"value": soft["multisample"]["error"]["mae"], "limit": 0.02,
                            "met": soft["multisample"]["error"]["mae"] <= 0.02},
    }
    if at2048:
        g["shadowmap_2048_5x5"] = {"value": at2048[0]["overall"], "limit": 0.01, "met": at2048[0]["overall"] <= 0.01}
    if len(curve) > 1:
        g["monotonic_256_to_4096"] = {"value": curve, "met": bool(np.all(np.diff(curve) < 0))}
    return g


def _html(report: dict) -> str:
    e = html.escape
    hard, soft = report["hard"], report["soft"]

    def img(src, caption, width=None):
        w = f' width="{width}"' if width else ""
        return f'<figure><img src="{e(src)}"{w}><figcaption>{e(caption)}</figcaption></figure>'

    rows = "".join(
        f"<tr><td>{e(r['method'])}</td><td>{r['resolution']}</td><td>{e(r['kernel'])}</td><td>{e(r['bias'])}</td>"
        f"<td>{100 * r['overall']:.3f}</td><td>{100 * r['edge']:.2f}</td><td><a href=\"{e(r['mask'])}\">mask</a></td></tr>"
        for r in hard["shadow_maps"])
    rows += "".join(
        f"<tr><td>{e(v['method'])}</td><td>-</td><td>-</td><td>-</td><td>{100 * v['overall']:.3f}</td>"
        f"<td>{100 * v['edge']:.2f}</td><td><a href=\"{e(v['mask'])}\">mask</a></td></tr>" for v in hard["volumes"].values())
    def measured(v):
        return f"{v:.5f}" if isinstance(v, float) else json.dumps(v)

    goals = "".join(
        f"<tr><td>{e(k)}</td><td>{e(measured(v['value']))}</td><td>{e(str(v.get('limit', '')))}</td>"
        f"<td>{'yes' if v['met'] else 'NO'}</td></tr>" for k, v in report["goals"].items())
    softrows = "".join(
        f"<tr><td>{e(k)}</td><td>{v['error']['mae']:.4f}</td><td>{v['error']['mae_penumbra']:.4f}</td>"
        f"<td>{1000 * v['frame_time_s']:.1f}</td></tr>" for k, v in soft.items() if isinstance(v, dict) and "error" in v)
    ft = "".join(f"<tr><td>{e(k)}</td><td>{1000 * v['seconds']:.1f}</td><td>{v['ratio_to_none']:.2f}</td>"
                 f"<td>{v['bakes'] if v['bakes'] is not None else '-'}</td><td>{v['frames']}</td></tr>"
                 for k, v in report["frame_times"].items())
    closeups = "".join(img(p, c, 240) for c, p in hard["closeups"].items())
    biases = "".join(img(p, c, 300) for c, p in hard["images"].items())
    softimgs = img(soft["monte_carlo"]["image"], f"Monte Carlo ({soft['monte_carlo']['samples']} rays/pixel)", 256)
    softimgs += "".join(img(v["image"], f"{k} visibility", 256) + img(v["lit"], f"{k} shaded", 256)
                        for k, v in soft.items() if isinstance(v, dict) and "lit" in v)
    cache = report["cache"]
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>Shadows vs ray-traced truth</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:auto}} table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}} figure{{display:inline-block;margin:4px}}
img{{image-rendering:pixelated}}</style></head><body>
<h1>Shadow techniques against ray-traced ground truth</h1>
<h2>Goals</h2><table><tr><th>goal</th><th>measured</th><th>limit</th><th>met</th></tr>{goals}</table>
<h2>Hard shadows ({hard['size'][0]}x{hard['size'][1]}, edge band {hard['edge_band_px']} px)</h2>
{img(hard['plot'], 'misclassified pixels vs shadow-map resolution (the jaggies)', 900)}
<h3>Edge close-ups</h3>{closeups}
<h3>Bias: acne vs peter-panning</h3>{biases}
<table><tr><th>method</th><th>resolution</th><th>kernel</th><th>bias</th><th>misclassified %</th><th>edge band %</th><th></th></tr>{rows}</table>
<p>Camera inside a shadow (square scene): z-pass {100 * hard['volumes_camera_in_shadow']['zpass']['overall']:.2f}%,
z-fail {100 * hard['volumes_camera_in_shadow']['zfail']['overall']:.4f}% misclassified.</p>
<h2>Soft shadows: spherical area light, radius {soft['light_radius']}</h2>
{img(soft['plot'], 'mean absolute visibility error', 500)}<br>{softimgs}
<table><tr><th>method</th><th>MAE</th><th>MAE penumbra</th><th>frame ms</th></tr>{softrows}</table>
<p>Monte Carlo's own error (two independent estimates): {soft['monte_carlo']['own_error']['mae']:.5f}
overall, {soft['monte_carlo']['own_error']['mae_penumbra']:.4f} in the penumbra.</p>
<h2>Frame time (camera orbiting; ratio to no shadows, same run)</h2>
<table><tr><th>method</th><th>ms</th><th>ratio</th><th>shadow bakes</th><th>frames</th></tr>{ft}</table>
<p>Shadow-map cache: {cache['after_first_frame']} bake after the first frame, {cache['after_5_camera_moves']}
after five camera moves, {cache['after_light_move']} after moving the light.</p>
<h2>Analytic scenes</h2><pre>{e(json.dumps(report['analytic'], indent=1))}</pre>
</body></html>"""


def build_report(out: Path, *, quick: bool = False, size: int | None = None, progress: Progress | None = None) -> dict:
    """Run the whole sweep and write the report into ``out`` (atomically)."""
    plan = QUICK if quick else FULL
    size = int(size or plan.size)
    progress = progress or Progress()
    with staged_directory(out) as tmp:
        t0 = time.perf_counter()
        hard = _hard_sweep(plan, tmp, progress, size)
        soft = _soft_sweep(plan, tmp, progress)
        with progress.stage("cache", "shadow-map cache counter"):
            cache = _cache_check(min(size, 256))
        frames = _frame_times(plan, progress, size)
        analytic = _analytic(plan, progress)
        report = {"quick": quick, "hard": hard, "soft": soft, "cache": cache, "frame_times": frames,
                  "analytic": analytic, "renderer": "VTK OpenGL2 (off-screen)"}
        report["goals"] = _goals(hard, soft, plan)
        report["seconds"] = time.perf_counter() - t0
        (tmp / "shadows.json").write_text(json.dumps(report, indent=1))
        (tmp / "shadows.html").write_text(_html(report))
    return report


def run(args) -> int:
    """Entry point of ``meshlab-vis shadows``; returns the exit status."""
    # Errors propagate: the CLI prints MeshlabVisError as one line and exits non-zero.
    report = build_report(Path(args.out), quick=args.quick, size=args.size)
    for k, v in report["goals"].items():
        value = v["value"] if not isinstance(v["value"], float) else f"{v['value']:.5f}"
        print(f"{k:32s} {value}  {'met' if v['met'] else 'NOT MET'}", file=sys.stderr)
    print(f"wrote {Path(args.out) / 'shadows.html'}", file=sys.stderr)
    return 0

