"""Frame time of each surface-detail material against plain Phong, measured in the same run.

    python benchmarks/bench_materials.py [--size 1024] [--repeats 5] [--angle 60]

Every material shades the same 512-triangle plane (tiled bricks, the gallery's knobs)
filling most of a size x size view at ``angle`` degrees from the normal, no shadow pass.
Frames of all materials are interleaved (load from other processes hits all alike).
Prints median milliseconds per frame and the ratio to Phong; the goals are at most 2x,
and at most 4x for parallax occlusion (relief) mapping.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from data_gen.textures import bricks, bush, height_normals, specular_mask, tile_plane
from meshlab_vis.bake.images import encode_normals
from meshlab_vis.defaults import MATERIALS
from meshlab_vis.geometry.tangents import compute_tangents
from meshlab_vis.render import materials as M
from meshlab_vis.render.scene import Camera, KeyLight, make_actor, make_lights

#: Ratio goals by material name (the rest: 2x).
GOALS = {"relief": 4.0, "relief_self_shadow": 4.0}


def materials(light: KeyLight):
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


def open_window(actor, camera: Camera, light: KeyLight, size: int):
    """An off-screen plotter showing one actor, rendered once (compile and upload)."""
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=(size, size), lighting="none")
    pl.renderer.AddActor(actor)
    for vl in make_lights(light):
        pl.renderer.AddLight(vl)
    camera.apply(pl.camera)
    pl.renderer.ResetCameraClippingRange()
    pl.ren_win.Render()
    return pl


def frame_times(windows: dict, rounds: int) -> dict:
    """Median seconds per frame of each window. Frames are interleaved (one of each
    window per round), so load from other processes hits every material alike."""
    times = {name: [] for name in windows}
    for _ in range(rounds):
        for name, pl in windows.items():
            t0 = time.perf_counter()
            pl.ren_win.Render()
            pl.ren_win.WaitForCompletion()
            times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(t) for name, t in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--angle", type=float, default=60.0, help="view angle from the normal, degrees")
    args = parser.parse_args()
    mesh = compute_tangents(tile_plane(16))
    a = np.radians(args.angle)
    camera = Camera(position=(0.0, -2.0 * np.sin(a), 2.0 * np.cos(a)), focal_point=(0.0, 0.0, 0.0),
                    view_up=(0.0, 1.0, 0.0), view_angle=30.0)
    light = KeyLight(position=(-1.2, 1.6, 2.4), focal_point=(0.0, 0.0, 0.0), cone_angle=45.0)
    windows = {name: open_window(make_actor(mesh, mat), camera, light, args.size) for name, mat in materials(light)}
    try:
        times = frame_times(windows, args.repeats)
    finally:
        for pl in windows.values():
            pl.close()
    base = times["phong"]
    print(f"{args.size} x {args.size}, view {args.angle:g} deg from the normal, median of {args.repeats} "
          "interleaved frames")
    print(f"{'material':28s} {'ms/frame':>9s} {'x phong':>8s} {'goal':>6s}")
    for name, t in times.items():
        goal = GOALS.get(name, 2.0)
        ratio = t / base
        print(f"{name:28s} {1000 * t:9.1f} {ratio:8.2f} {goal:5.0f}x {'' if ratio <= goal else 'OVER'}")


if __name__ == "__main__":
    main()
