"""Frame time of each surface-detail material against plain Phong, measured in the same run.

    python benchmarks/bench_materials.py [--size 1024] [--repeats 21] [--warmup 2] [--angle 60]
                                         [--msaa 0] [--only relief,parallax]

Every material shades the same 512-triangle plane (tiled bricks, the gallery's knobs)
filling most of a size x size view at ``angle`` degrees from the normal, no shadow pass.
All materials are drawn in one window (one GL context, the same camera and lights, MSAA
as the demo renders: off by default): each material is an actor of the same renderer and
only one is visible per frame. Every actor's first frame (shader compilation, texture
upload) and ``warmup`` more rounds are not timed; then frames of all materials are
interleaved, one of each per round (load from other processes hits all alike).
Prints the median milliseconds per frame with the interquartile range, and the ratio to
Phong: the median over the rounds of the frame's time over Phong's frame of the same
round (paired, so load that changes during the run cancels), with the ratio of the
medians beside it; the goals are at most 2x, and at most 4x for parallax occlusion
(relief) mapping with or without self-shadowing.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from data_gen.textures import bricks, bush, height_normals, specular_mask, tile_plane
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.defaults import DEMO, MATERIALS
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.render import materials as M
from meshlab_vis.render.light import Light, key_light
from meshlab_vis.render.scene import make_actor, make_lights
from meshlab_vis.render.shadow_scene import Camera

#: Ratio goals by material name (the rest: 2x).
GOALS = {"relief": 4.0, "relief_self_shadow": 4.0}


def materials(light: Light):
    """(label, material) of every material measured, Phong first."""
    tiles, depth = MATERIALS.brick_tiles, MATERIALS.brick_depth
    h, albedo = bricks(MATERIALS.texture_res)
    nm = encode_normals(height_normals(h, depth, 2.0 / tiles))
    yield "phong", M.PhongMaterial()
    yield "normal_map", M.NormalMapMaterial(nm, tiles=tiles)
    yield "normal_map_tangent_space", M.TangentSpaceNormalMapMaterial(nm, light, tiles=tiles)
    yield "normal_map_object_space", M.ObjectSpaceNormalMapMaterial(nm)
    yield "bump_offsets", M.BumpOffsetMaterial(nm[..., :2] * 2 - 1, scale=0.3, tiles=tiles)
    yield "bump_height", M.HeightBumpMaterial(h, depth, 2.0, tiles=tiles)
    yield "displacement", M.DisplacementMaterial(h, depth, midlevel=1.0, world_per_uv=2.0, tiles=tiles)
    yield "parallax", M.ParallaxMaterial(h, nm, depth, 2.0, tiles=tiles, albedo=albedo)
    yield "relief", M.ReliefMaterial(h, nm, depth, 2.0, tiles=tiles, albedo=albedo, self_shadow=False)
    yield "relief_self_shadow", M.ReliefMaterial(h, nm, depth, 2.0, tiles=tiles, albedo=albedo)
    yield "specular_map", M.SpecularMapMaterial(specular_mask(MATERIALS.texture_res), tiles=tiles)
    yield "alpha_map", M.AlphaMapMaterial(bush(MATERIALS.texture_res)[0], albedo=albedo)
    yield "light_map", M.LightMapMaterial(np.dstack([h, h, h]))


def open_window(camera: Camera, light: Light, size: int, msaa: int):
    """An off-screen plotter with the key and fill lights and the camera, no actors yet."""
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=(size, size), lighting="none")
    pl.ren_win.SetMultiSamples(int(msaa))
    for vl in make_lights(light):
        pl.renderer.AddLight(vl)
    camera.apply(pl.camera)
    return pl


def frame_times(pl, actors: dict, rounds: int, warmup: int) -> dict:
    """Seconds per frame of each actor drawn alone in ``pl``, ``rounds`` timed frames each.

    The first frame of each actor and ``warmup`` more rounds are not timed; timed frames
    are interleaved, one of each actor per round."""

    def show(name):
        for other, actor in actors.items():
            actor.SetVisibility(other == name)

    times = {name: [] for name in actors}
    for r in range(warmup + rounds):
        for name in actors:
            show(name)
            t0 = time.perf_counter()
            pl.ren_win.Render()
            pl.ren_win.WaitForCompletion()
            if r >= warmup:
                times[name].append(time.perf_counter() - t0)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=21, help="timed frames per material")
    parser.add_argument("--warmup", type=int, default=2, help="untimed rounds after each material's first frame")
    parser.add_argument("--angle", type=float, default=60.0, help="view angle from the normal, degrees")
    parser.add_argument("--msaa", type=int, default=DEMO.multi_samples, help="MSAA samples per pixel (0: off)")
    parser.add_argument("--only", default="", help="comma-separated materials to measure (Phong always is)")
    args = parser.parse_args()
    mesh = compute_tangents(tile_plane(16))
    a = np.radians(args.angle)
    camera = Camera(position=(0.0, -2.0 * np.sin(a), 2.0 * np.cos(a)), focal_point=(0.0, 0.0, 0.0),
                    view_up=(0.0, 1.0, 0.0), view_angle=30.0)
    light = key_light(position=(-1.2, 1.6, 2.4), focal_point=(0.0, 0.0, 0.0), cone_angle=45.0)
    only = {s for s in args.only.split(",") if s}
    pl = open_window(camera, light, args.size, args.msaa)
    try:
        actors = {}
        for name, mat in materials(light):
            if name == "phong" or not only or name in only:
                actors[name] = make_actor(mesh, mat)
                pl.renderer.AddActor(actors[name])
        pl.renderer.ResetCameraClippingRange()
        load = os.getloadavg()[0]
        times = frame_times(pl, actors, args.repeats, args.warmup)
    finally:
        pl.close()
    base = np.asarray(times["phong"])
    print(f"{args.size} x {args.size}, view {args.angle:g} deg from the normal, MSAA {args.msaa}, median of "
          f"{args.repeats} interleaved frames after {args.warmup} warm-up rounds; load average {load:.2f} at the start")
    print(f"{'material':28s} {'ms/frame':>9s} {'IQR ms':>13s} {'x phong':>8s} {'(medians)':>9s} {'goal':>5s}")
    for name, t in times.items():
        goal = GOALS.get(name, 2.0)
        q1, med, q3 = np.percentile(t, [25, 50, 75])
        ratio = float(np.median(np.asarray(t) / base))
        print(f"{name:28s} {1000 * med:9.1f} {1000 * q1:6.1f}-{1000 * q3:6.1f} {ratio:8.2f} {med / np.median(base):9.2f} "
              f"{goal:4.0f}x {'' if ratio <= goal else 'OVER'}")


if __name__ == "__main__":
    main()
