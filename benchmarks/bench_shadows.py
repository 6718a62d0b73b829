"""Frame time of each shadow technique against no shadows, measured in the same run.

    python benchmarks/bench_shadows.py [--size 512] [--repeats 5]

Every technique renders the sweep scene (bunny, fence, sphere over a ground plane) with
the camera orbiting a few degrees per frame, as an interactive view would; shadow maps
stay cached while only the camera moves (the bake count is printed to show it). Prints
median seconds per frame and the ratio to the no-shadow baseline.
"""

from __future__ import annotations

import argparse

from data_gen.scenes import sweep_scene
from meshlab_vis.defaults import SHADOWS
from meshlab_vis.render.shadow_volumes import ShadowVolumes
from meshlab_vis.render.shadows import PCSS, MultiSampleAreaLight, NoShadows, ShadowMap, ShadowView


def techniques():
    """(name, factory, area light?) of every technique measured."""
    yield "none", NoShadows, False
    for res in (1024, 2048, 4096):
        for kernel in ("1", "5x5", "poisson"):
            yield f"shadow map {res} {kernel}", (lambda r=res, k=kernel: ShadowMap(r, k)), False
    yield "PCSS 2048", lambda: PCSS(2048), True
    yield f"multi-sample {SHADOWS.area_samples} x {SHADOWS.area_resolution}", MultiSampleAreaLight, True
    yield "volumes z-pass", lambda: ShadowVolumes("zpass"), False
    yield "volumes z-fail", lambda: ShadowVolumes("zfail"), False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    size = (args.size, args.size)
    base = None
    print(f"{'technique':32s} {'ms/frame':>9s} {'x none':>8s} {'bakes':>6s}")
    for name, make, area in techniques():
        scene = sweep_scene("spot", area_radius=SHADOWS.area_radius if area else 0.0)
        with ShadowView(scene, make(), size) as view:
            t = view.frame_time(args.repeats, camera_step=3.0)
            bakes = getattr(view.technique, "bakes", "-")
        base = base or t
        print(f"{name:32s} {1000 * t:9.1f} {t / base:8.2f} {bakes!s:>6s}")


if __name__ == "__main__":
    main()
