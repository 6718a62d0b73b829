"""The bake's health for reports: where the normal map is not to be trusted.

From a bake's per-texel flags (``bake.health``): a picture of the atlas and the LOD
rendered off-screen with the flagged texels coloured, and a table of the counts. Red:
inverted texels (the normal points into the LOD surface) that are the bake's defects;
orange: inverted where the true surface turns more than 90 degrees from the LOD (right,
the LOD is too coarse there); blue: fallback (the cage found no surface, a recovery step
did); magenta: miss (no surface found at all). Grey: texels without a flag.
"""

from __future__ import annotations

import html

import numpy as np

from meshlab_vis.analysis.uv_figures import render_views
from meshlab_vis.bake.health import FALLBACK, INVERTED, MISS, TURNED
from meshlab_vis.io.images import write_png_atomic
from meshlab_vis.mesh import Mesh

#: Colours (sRGB uint8) by kind, in the order the pictures paint them (later wins).
COLOURS = {
    "clean": (200, 200, 200),
    "turned": (240, 150, 20),
    "fallback": (40, 90, 220),
    "defect": (220, 30, 30),
    "miss": (200, 0, 200),
}
OUTSIDE = (255, 255, 255)
#: Texels around each flagged one painted too on the model (a lone texel is smaller
#: than a pixel of a view).
MODEL_GROW = 3


def flag_codes(flags: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """Per texel the index into :data:`COLOURS` of its worst kind (higher = worse),
    -1 outside the charts; (res, res) int8."""
    code = np.where(covered, 0, -1).astype(np.int8)
    inverted = (flags & INVERTED) != 0
    turned = (flags & TURNED) != 0
    for value, where in ((1, inverted & turned), (2, (flags & FALLBACK) != 0), (3, inverted & ~turned),
                         (4, (flags & MISS) != 0)):
        code[where & covered] = np.maximum(code[where & covered], value)
    return code


def _palette(code: np.ndarray) -> np.ndarray:
    table = np.array([OUTSIDE, *COLOURS.values()], np.uint8)
    return table[code.astype(np.int64) + 1]


def _max_pool(code: np.ndarray, k: int) -> np.ndarray:
    """Blocks of k x k texels reduced to their worst code (a flagged texel stays
    visible when the picture is smaller than the map)."""
    if k <= 1:
        return code
    h, w = (code.shape[0] // k) * k, (code.shape[1] // k) * k
    return code[:h, :w].reshape(h // k, k, w // k, k).max(axis=(1, 3))


def atlas_health_image(flags: np.ndarray, covered: np.ndarray, max_side: int = 1024) -> np.ndarray:
    """The atlas with each texel coloured by its flag (:data:`COLOURS`), white outside
    the charts; at most ``max_side`` pixels (blocks keep their worst texel); (h, w, 3)
    uint8, top row = v = 1 as the map files."""
    code = flag_codes(flags, covered)
    k = int(np.ceil(code.shape[0] / max_side))
    return np.ascontiguousarray(np.flipud(_palette(_max_pool(code, k))))


def model_health_views(low: Mesh, flags: np.ndarray, covered: np.ndarray, *, size: int = 512) -> list[np.ndarray]:
    """The LOD rendered off-screen from two sides with the flag colours as its texture
    (flagged texels grown by ``MODEL_GROW``); (size, size, 3) uint8 each."""
    from scipy.ndimage import maximum_filter

    # Gutter texels take their neighbours' colours too (views sample across chart edges).
    code = maximum_filter(flag_codes(flags, covered), size=2 * MODEL_GROW + 1, mode="nearest").clip(0, None)
    texture = _palette(code).astype(np.float32) / 255.0
    return render_views(low, texture, size=size)


def health_rows(health: dict) -> list[tuple[str, str]]:
    """Table rows (label, value) of ``bake.health.health_counts``' dict."""
    labels = {
        "inverted": "inverted texels (normal into the LOD)",
        "turned": "  of which the true surface turns > 90 deg (orange)",
        "defect": "  of which defects (red; goal <= 1%)",
        "fallback": "fallback texels (blue: found after the cage missed)",
        "miss": "miss texels (magenta: no surface found)",
    }
    rows = [("covered texels", f"{health['covered_texels']:,}")]
    for key, label in labels.items():
        rows.append((label, f"{health[key]['texels']:,} ({100 * health[key]['fraction']:.3f}%)"))
    return rows


#: The pictures :func:`write_health` writes (relative to a report's folder).
HEALTH_FILES = ("health_atlas.png", "health_model.png")


def health_images(bake, low: Mesh, size: int = 512) -> dict[str, np.ndarray]:
    """The pictures of :data:`HEALTH_FILES` of ``bake`` (a ``bake.maps.BakeResult``) on
    ``low``, file name -> (h, w, 3) uint8: the atlas picture and the model's two views
    side by side (each view at most ``size`` pixels)."""
    covered = bake.coverage > 0
    views = model_health_views(low, bake.flags, covered, size=min(size, 512))
    return {HEALTH_FILES[0]: atlas_health_image(bake.flags, covered), HEALTH_FILES[1]: np.concatenate(views, axis=1)}


def write_health(folder, bake, low: Mesh, size: int = 512) -> None:
    """Write :func:`health_images` into ``folder`` (a Path)."""
    for name, image in health_images(bake, low, size).items():
        write_png_atomic(folder / name, image)


def health_html(health: dict, rule: str, atlas_src: str = HEALTH_FILES[0], model_src: str = HEALTH_FILES[1]) -> str:
    """The report's "bake health" section: the table and the two pictures."""
    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in health_rows(health))
    legend = ", ".join(f"{name}: rgb{colour}" for name, colour in COLOURS.items())
    return f"""<h2>Bake health (rule: {html.escape(rule)})</h2>
<table>{body}</table>
<div class="row"><img src="{atlas_src}" alt="bake health on the atlas">
<img src="{model_src}" alt="bake health on the model"></div>
<p>Flagged texels on the atlas (left) and on the LOD (right, two sides). {html.escape(legend)}.</p>
"""
