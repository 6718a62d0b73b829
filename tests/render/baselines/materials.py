"""Stored image baselines of a few surface-detail materials.

Each case renders one material on the unit plane at 96 x 96 pixels, no shadow pass,
and is compared with ``tests/render/baselines/<case>.png`` by ``tests/render/test_baselines.py``.
Regenerate the PNGs (after a deliberate change of a material's look) with::

    python tests/render/baselines/materials.py

and look at them before committing: the test trusts whatever is stored.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

#: Side of every baseline image, pixels.
SIZE = 96
#: Where the PNGs live (next to this file).
DIRECTORY = Path(__file__).resolve().parent


def _scene():
    """The shared plane (with tangents), camera 50 degrees from the normal and key light."""
    from data_gen.textures import tile_plane
    from meshlab_vis.geometry.tangents import compute_tangents
    from meshlab_vis.render.light import key_light
    from meshlab_vis.render.shadow_scene import Camera

    plane = compute_tangents(tile_plane(16))
    a = np.radians(50.0)
    camera = Camera(position=(0.0, -2.6 * np.sin(a), 2.6 * np.cos(a)), focal_point=(0.0, 0.0, 0.0),
                    view_up=(0.0, 1.0, 0.0), view_angle=30.0)
    light = key_light(position=(-1.2, 1.6, 2.4), focal_point=(0.0, 0.0, 0.0), cone_angle=45.0)
    return plane, camera, light


def _materials() -> dict:
    """Case name -> material, on a small seeded brick wall tiled twice."""
    from data_gen.textures import bricks, bush, height_normals
    from meshlab_vis.bake.images import encode_normals
    from meshlab_vis.render import materials as M

    tiles, depth = 2, 0.08
    h, albedo = bricks(64)
    nm = encode_normals(height_normals(h, depth, 2.0 / tiles))
    return {
        "normal_map": M.NormalMapMaterial(nm, tiles=tiles, albedo=albedo),
        "displacement": M.DisplacementMaterial(h, depth, midlevel=1.0, world_per_uv=2.0, tiles=tiles),
        "relief_self_shadow": M.ReliefMaterial(h, nm, depth, 2.0, tiles=tiles, albedo=albedo),
        "alpha_map": M.AlphaMapMaterial(bush(64)[0], albedo=albedo),
    }


#: The cases, in a fixed order.
CASES = ("normal_map", "displacement", "relief_self_shadow", "alpha_map")


def baseline_path(case: str) -> Path:
    """The stored PNG of ``case``."""
    return DIRECTORY / f"{case}.png"


def render_case(case: str) -> np.ndarray:
    """The (SIZE, SIZE, 3) uint8 render of ``case``."""
    from meshlab_vis.render.offscreen import render_view
    from meshlab_vis.render.scene import make_actor

    plane, camera, light = _scene()
    material = _materials()[case]
    return render_view([make_actor(plane, material)], camera, light, size=SIZE, shadows=False, repeats=0).image


def main() -> int:
    """Render every case and overwrite its PNG."""
    from meshlab_vis.io.images import write_png_atomic

    for case in CASES:
        write_png_atomic(baseline_path(case), render_case(case))
        print(f"wrote {baseline_path(case).name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
