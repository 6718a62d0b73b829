"""Which texels of a bake to distrust: flags per texel and their counts.

A texel is *inverted* when its tangent-space normal points into the LOD surface (z < 0):
black in a lit view. It is *turned* as well when most of its samples hit a face met
from the front by the cage rule's ray (from outside) that itself turns more than 90
degrees from the LOD's normal: the true surface does turn there (a deep fold, a thin
fin), the bake is right and the LOD is too coarse; the other inverted texels are the
bake's defects (an inner shell or the back of a sheet taken for the surface). Under the
nearest-surface rule no texel is classed turned (a surface found from the LOD need not
be the one a viewer sees), so all its inverted texels count as defects. A texel is a
*fallback* when a sample's rays found no surface within the cage and a recovery step (a
deeper cage, unbounded rays, the closest-point search) found one, and a *miss* when no
surface was found at all (the nearest vertex's normal was used).
"""

from __future__ import annotations

import numpy as np

from meshlab_vis.bake.raster import UVSamples

#: Bits of the per-texel flags (``BakeResult.flags``).
INVERTED, TURNED, FALLBACK, MISS = 1, 2, 4, 8
#: Flag names in bit order, as reports list them.
FLAG_NAMES = {"inverted": INVERTED, "turned": TURNED, "fallback": FALLBACK, "miss": MISS}


def texel_flags(uvs: UVSamples, normal_ts: np.ndarray, covered: np.ndarray, turned: np.ndarray,
                fallback: np.ndarray, miss: np.ndarray) -> np.ndarray:
    """Per-texel flags (res, res) uint8, bits :data:`FLAG_NAMES`.

    uvs : the bake's samples; normal_ts : (res, res, 3) the tangent-space map; covered :
    (res, res) bool texels inside a chart; turned, fallback, miss : (k,) bool per sample
    (a front-facing hit on a face turned away from the LOD; found by a recovery step;
    found by none).
    """
    res = uvs.res
    size = res * res
    inverted = covered.ravel() & (normal_ts[..., 2].ravel() < 0)
    counts = np.bincount(uvs.texel, minlength=size)
    turned_frac = np.bincount(uvs.texel, weights=turned, minlength=size) / np.maximum(counts, 1)
    flags = np.zeros(size, np.uint8)
    flags[inverted] |= INVERTED
    flags[inverted & (turned_frac >= 0.5)] |= TURNED
    flags[uvs.texel[fallback]] |= FALLBACK
    flags[uvs.texel[miss]] |= MISS
    return flags.reshape(res, res)


def health_counts(flags: np.ndarray, covered: np.ndarray) -> dict:
    """Counts and fractions (of the covered texels) of each flag, and of the inverted
    texels that are not turned (``defect``: the ones a better bake would fix).

    Returns {"covered_texels": n, "inverted": {"texels": k, "fraction": f}, ...} for
    inverted, turned, defect, fallback and miss (JSON-ready).
    """
    covered = covered.astype(bool)
    n = int(covered.sum())
    out: dict = {"covered_texels": n}
    on = flags[covered]
    masks = {name: (on & bit) != 0 for name, bit in FLAG_NAMES.items()}
    masks["defect"] = masks["inverted"] & ~masks["turned"]
    for name in ("inverted", "turned", "defect", "fallback", "miss"):
        k = int(masks[name].sum())
        out[name] = {"texels": k, "fraction": k / max(n, 1)}
    return out
