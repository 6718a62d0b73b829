"""Compiled per-sample loops of the baker (numba, compiled once and cached on disk).

The baker handles about ten million texel samples at 2048^2 x 4; every numpy pass over
them costs milliseconds, and the per-sample work between two ray casts is a dozen
passes. These loops do that work in one pass each, without temporaries, and release the
GIL, so the baker's worker threads run them on all cores. Each kernel is the loop form
of a numpy expression kept beside it in the tests. The loops that call Embree are in
:mod:`meshlab_vis.geometry.ray_kernels`.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic


@njit(cache=True, nogil=True)
def interpolate(W, face, bary, p, n, t4):  # pragma: no cover - compiled
    """Barycentric interpolation of per-corner attributes.

    W : (m, 3, 10) float32 per face corner: position (3), normal (3), tangent (4);
    face (k,) int, bary (k, 3) float32. Writes p (k, 3), n (k, 3), t4 (k, 4) float32.
    """
    for i in range(face.shape[0]):
        f = face[i]
        b0, b1, b2 = bary[i, 0], bary[i, 1], bary[i, 2]
        for c in range(3):
            p[i, c] = b0 * W[f, 0, c] + b1 * W[f, 1, c] + b2 * W[f, 2, c]
            n[i, c] = b0 * W[f, 0, 3 + c] + b1 * W[f, 1, 3 + c] + b2 * W[f, 2, 3 + c]
        for c in range(4):
            t4[i, c] = b0 * W[f, 0, 6 + c] + b1 * W[f, 1, 6 + c] + b2 * W[f, 2, 6 + c]


#: Samples ahead whose high-mesh face data ``shade_hits`` prefetches (the faces hit
#: by neighbouring rays lie far apart in memory: each one is a cache miss otherwise).
PREFETCH_AHEAD = 16


@intrinsic
def _prefetch(typingctx, arr, index):
    """Hint the CPU to load ``arr[index]`` (first axis) into cache (llvm.prefetch: read,
    high locality); no effect on results."""

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        at = [context.cast(builder, args[1], signature.args[1], types.intp)]
        at += [context.get_constant(types.intp, 0)] * (aryty.ndim - 1)
        ptr = builder.bitcast(cgutils.get_item_pointer(context, builder, aryty, ary, at), ir.IntType(8).as_pointer())
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [ptr.type, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        builder.call(fn, [ptr, i32(0), i32(3), i32(1)])
        return context.get_dummy_value()

    return types.void(arr, index), codegen


@njit(cache=True, nogil=True)
def shade_hits(corner_n, face, u, v, T, B, N, nh, ts, low_face, log_footprint, source,
               colour):  # pragma: no cover - compiled
    """What the baker reads off the high mesh at each hit, in one pass: the unit
    interpolated normal and its tangent-space form (where ``corner_n`` has rows) and the
    surface colour (where ``colour`` has rows).

    face (k,) int (-1: no hit, face 0 is used), u, v (k,) float32 barycentrics of
    corners 1 and 2 of the hit.
    Normals: corner_n (M, 3, 3) float32 vertex normals per face corner ((0, 3, 3): no
    normals), T, B, N (k, 3) float32 frames; writes nh (k, 3) and ts (k, 3) = (nh . T,
    nh . B, nh . N).
    Colour: low_face (k,) int picks each sample's entry of log_footprint (float32, log2
    of the world area one sample stands for: per low face in the baker, per sample for
    ``bake.colour.ColourSource.lookup``); ``source`` the arrays of
    ``bake.colour.ColourSource.arrays``; writes colour (k, 4) float32 linear RGBA:
    material factor x trilinear texture x vertex colour ((0, 4): no colour).
    Texture lookups are bilinear in the levels around the footprint (texels one uint32
    of sRGB RGBA8 each, red in the low byte, decoded through the 256-entry table
    ``decode``; alpha linear). Coordinates outside [0, 1] repeat the texture (tiling),
    but no lookup blends texels across the texture's edge: UVs of a texture that does
    not tile reach its border texels exactly (an edge-clamped lookup inside each
    repeat).
    """
    k = face.shape[0]
    normals, coloured = corner_n.shape[0] > 0, colour.shape[0] > 0
    # Unpacked once: an array taken from a tuple (or passed to an inlined helper) inside
    # the loop costs two atomic reference count updates per sample.
    face_data, corner_col, factor, mat_levels, levels, texels, decode = source
    vertex_coloured = corner_col.shape[0] > 0
    one, zero = np.float32(1.0), np.float32(0.0)
    byte, s8, s16, s24 = np.uint32(255), np.uint32(8), np.uint32(16), np.uint32(24)
    for i in range(k):
        if i + PREFETCH_AHEAD < k:
            ahead = max(face[i + PREFETCH_AHEAD], 0)
            if normals:
                _prefetch(corner_n, ahead)
            if coloured:
                _prefetch(face_data, ahead)
        f = max(face[i], 0)
        w1, w2 = u[i], v[i]
        if normals:
            n0 = 1.0 - w1 - w2  # float64: the normals' interpolation as it always was
            x = n0 * corner_n[f, 0, 0] + w1 * corner_n[f, 1, 0] + w2 * corner_n[f, 2, 0]
            y = n0 * corner_n[f, 0, 1] + w1 * corner_n[f, 1, 1] + w2 * corner_n[f, 2, 1]
            z = n0 * corner_n[f, 0, 2] + w1 * corner_n[f, 1, 2] + w2 * corner_n[f, 2, 2]
            inv = 1.0 / max(np.sqrt(x * x + y * y + z * z), 1e-30)
            x, y, z = x * inv, y * inv, z * inv
            nh[i, 0], nh[i, 1], nh[i, 2] = x, y, z
            ts[i, 0] = x * T[i, 0] + y * T[i, 1] + z * T[i, 2]
            ts[i, 1] = x * B[i, 0] + y * B[i, 1] + z * B[i, 2]
            ts[i, 2] = x * N[i, 0] + y * N[i, 1] + z * N[i, 2]
        if not coloured:
            continue
        w0 = one - w1 - w2
        m = int(face_data[f, 7])
        r, g, b, a = factor[m, 0], factor[m, 1], factor[m, 2], factor[m, 3]
        first, count = mat_levels[m, 0], mat_levels[m, 1]
        if count > 0:
            s = w0 * face_data[f, 0] + w1 * face_data[f, 2] + w2 * face_data[f, 4]
            t = w0 * face_data[f, 1] + w1 * face_data[f, 3] + w2 * face_data[f, 5]
            s, t = s - np.floor(s), one - (t - np.floor(t))  # repeat; rows from the top
            # log2 of the level-0 texels one sample covers; its mip level is half that.
            covered = log_footprint[low_face[i]] + face_data[f, 6]
            lod = np.float32(0.5) * covered if covered > zero else zero
            top = np.float32(count - 1)
            lod = lod if lod < top else top
            l0 = int(lod)
            frac = lod - np.float32(l0)
            # Level l0 with weight 1 - frac, then (frac > 0) the next with weight frac.
            L, weight = first + l0, one - frac if frac > zero else one
            tr, tg, tb, ta = zero, zero, zero, zero
            for _ in range(2):
                offset, w, h = levels[L, 0], levels[L, 1], levels[L, 2]
                tx = s * np.float32(w) - np.float32(0.5)
                ty = t * np.float32(h) - np.float32(0.5)
                x0, y0 = np.floor(tx), np.floor(ty)
                fx, fy = tx - x0, ty - y0
                i0, j0 = int(x0), int(y0)
                i1 = i0 + 1 if i0 + 1 < w else w - 1
                j1 = j0 + 1 if j0 + 1 < h else h - 1
                i0 = i0 if i0 > 0 else 0
                j0 = j0 if j0 > 0 else 0
                # Unsigned indices (all in range): numba then skips the wraparound test.
                row0, row1 = np.uint64(offset + j0 * w), np.uint64(offset + j1 * w)
                c0, c1 = np.uint64(i0), np.uint64(i1)
                q00, q10, q01, q11 = texels[row0 + c0], texels[row0 + c1], texels[row1 + c0], texels[row1 + c1]
                w00, w10, w01, w11 = (one - fx) * (one - fy), fx * (one - fy), (one - fx) * fy, fx * fy
                tr += weight * (w00 * decode[q00 & byte] + w10 * decode[q10 & byte] + w01 * decode[q01 & byte]
                                + w11 * decode[q11 & byte])
                tg += weight * (w00 * decode[(q00 >> s8) & byte] + w10 * decode[(q10 >> s8) & byte]
                                + w01 * decode[(q01 >> s8) & byte] + w11 * decode[(q11 >> s8) & byte])
                tb += weight * (w00 * decode[(q00 >> s16) & byte] + w10 * decode[(q10 >> s16) & byte]
                                + w01 * decode[(q01 >> s16) & byte] + w11 * decode[(q11 >> s16) & byte])
                ta += weight * ((w00 * np.float32(q00 >> s24) + w10 * np.float32(q10 >> s24)
                                 + w01 * np.float32(q01 >> s24) + w11 * np.float32(q11 >> s24))
                                * np.float32(1.0 / 255.0))
                if not frac > zero:
                    break
                L, weight = first + (l0 + 1 if l0 + 1 < count else count - 1), frac
            r, g, b, a = r * tr, g * tg, b * tb, a * ta
        if vertex_coloured:
            r *= w0 * corner_col[f, 0, 0] + w1 * corner_col[f, 1, 0] + w2 * corner_col[f, 2, 0]
            g *= w0 * corner_col[f, 0, 1] + w1 * corner_col[f, 1, 1] + w2 * corner_col[f, 2, 1]
            b *= w0 * corner_col[f, 0, 2] + w1 * corner_col[f, 1, 2] + w2 * corner_col[f, 2, 2]
            a *= w0 * corner_col[f, 0, 3] + w1 * corner_col[f, 1, 3] + w2 * corner_col[f, 2, 3]
        colour[i, 0], colour[i, 1], colour[i, 2], colour[i, 3] = r, g, b, a


@njit(cache=True, nogil=True)
def fragment_frames(n, t4, T, B, N):  # pragma: no cover - compiled
    """``tangents.fragment_frame`` (the shader's TBN) as one loop: N = normalize(n),
    T = normalize(t - N (N . t)), B = sign(w) cross(N, T), float32.

    n (k, 3), t4 (k, 4); writes T, B, N (k, 3). Returns the number of samples whose
    tangent is parallel to the normal (T left zero there: the caller completes them
    with ``fragment_frame``, which picks a perpendicular).
    """
    bad = 0
    for i in range(n.shape[0]):
        nx, ny, nz = n[i, 0], n[i, 1], n[i, 2]
        inv = np.float32(1.0) / max(np.sqrt(nx * nx + ny * ny + nz * nz), np.float32(1e-30))
        nx, ny, nz = nx * inv, ny * inv, nz * inv
        tx, ty, tz = t4[i, 0], t4[i, 1], t4[i, 2]
        d = tx * nx + ty * ny + tz * nz
        tx, ty, tz = tx - d * nx, ty - d * ny, tz - d * nz
        length = np.sqrt(tx * tx + ty * ty + tz * tz)
        if length > np.float32(1e-30):
            tx, ty, tz = tx / length, ty / length, tz / length
        else:
            tx, ty, tz = np.float32(0.0), np.float32(0.0), np.float32(0.0)
            bad += 1
        s = np.float32(-1.0) if t4[i, 3] < 0.0 else np.float32(1.0)
        N[i, 0], N[i, 1], N[i, 2] = nx, ny, nz
        T[i, 0], T[i, 1], T[i, 2] = tx, ty, tz
        B[i, 0] = s * (ny * tz - nz * ty)
        B[i, 1] = s * (nz * tx - nx * tz)
        B[i, 2] = s * (nx * ty - ny * tx)
    return bad


@njit(cache=True, nogil=True)
def texel_means(texel, values, starts, stops, t0, t1, means, counts):  # pragma: no cover - compiled
    """Per-texel mean of sample values for the texels in [t0, t1): texel (k,) int,
    values (k, c) float32; the samples of those texels are the index ranges
    [starts[r], stops[r]). Adds into means (t, c) and counts (t,) float32
    (zero-initialized), then divides. Calls on disjoint texel ranges may run at once."""
    for r in range(starts.shape[0]):
        for i in range(starts[r], stops[r]):
            t = texel[i]
            counts[t] += 1.0
            for c in range(values.shape[1]):
                means[t, c] += values[i, c]
    for t in range(t0, t1):
        if counts[t] > 0.0:
            inv = np.float32(1.0) / counts[t]
            for c in range(means.shape[1]):
                means[t, c] *= inv


@njit(cache=True, nogil=True)
def through_rays(p, n, side, reach, o, d):  # pragma: no cover - compiled
    """Rays of ``nearest.nearest_one_ray_first``: from p - reach s n along s n, s = side
    (k,) +-1; p, n (k, 3) float32; writes o, d (k, 3)."""
    for i in range(p.shape[0]):
        s = side[i]
        for c in range(3):
            d[i, c] = s * n[i, c]
            o[i, c] = p[i, c] - reach * d[i, c]


@njit(cache=True, nogil=True)
def cage_rays(D, face, bary, p, cage, o, d):  # pragma: no cover - compiled
    """Rays of ``cage.cage_rays``: c = sum(b_i D[f, i]) per sample; o = p + cage c,
    d = -c. D (m, 3, 3) float32 unit directions per corner; face (k,) int, bary (k, 3),
    p (k, 3) float32; writes o, d (k, 3)."""
    for i in range(face.shape[0]):
        f = face[i]
        b0, b1, b2 = bary[i, 0], bary[i, 1], bary[i, 2]
        for c in range(3):
            x = b0 * D[f, 0, c] + b1 * D[f, 1, c] + b2 * D[f, 2, c]
            o[i, c] = p[i, c] + cage * x
            d[i, c] = -x


@njit(cache=True, nogil=True)
def cage_hits(o, d, t, face, p, N, ng, q, dist, turned):  # pragma: no cover - compiled
    """What the cage rule's hits give a sample, in one pass: the hit point q = o + t d,
    its signed distance along N, dist = (q - p) . N, and whether the hit face turns
    away from N (ng . N < 0). o, d, p, N (k, 3) float32; t (k,) float32, face (k,) int
    (-1: no hit: q = o, dist 0, not turned); ng (k, 3) float32 the hit faces' normals.
    Writes q (k, 3), dist (k,) float32 and turned (k,) bool."""
    for i in range(face.shape[0]):
        f = face[i]
        tt = t[i] if f >= 0 else np.float32(0.0)
        along, facing = np.float32(0.0), np.float32(0.0)
        for c in range(3):
            q[i, c] = o[i, c] + tt * d[i, c]
            along += (q[i, c] - p[i, c]) * N[i, c]
            if f >= 0:
                facing += ng[i, c] * N[i, c]
        dist[i] = along if f >= 0 else np.float32(0.0)
        turned[i] = facing < 0.0


@njit(cache=True, nogil=True)
def settle_through_hits(t, face, u, v, side, reach, out_face, out_u, out_v, out_dist, rest):  # pragma: no cover
    """Where the through ray's first hit lies at or beyond p (t >= reach), it is the
    answer (signed distance s (t - reach), or no hit at all): written to the out_
    arrays. The indices of the other samples go to ``rest``; returns their count."""
    m = 0
    for i in range(t.shape[0]):
        if t[i] >= reach:
            if face[i] >= 0:
                out_face[i], out_u[i], out_v[i] = face[i], u[i], v[i]
                out_dist[i] = side[i] * (t[i] - reach)
            else:
                out_face[i], out_u[i], out_v[i], out_dist[i] = -1, 0.0, 0.0, 0.0
        else:
            rest[m] = i
            m += 1
    return m


@njit(cache=True, nogil=True)
def dilate_ring(values, filled, y0, y1):  # pragma: no cover - compiled
    """One ring of dilation on rows [y0, y1): each empty texel with filled
    8-neighbours takes their mean and is marked 2 in filled (h, w) uint8 (1 = filled
    before this ring, read only); values (h, w, c) float32. Returns how many grew.
    Texels marked 2 are never read, so calls on disjoint row ranges may run at once;
    ``commit_ring`` then turns the 2s into 1s."""
    h, w, nc = values.shape
    grew = 0
    for y in range(y0, y1):
        for x in range(w):
            if filled[y, x] != 0:
                continue
            count = 0
            for yy in range(max(y - 1, 0), min(y + 2, h)):
                for xx in range(max(x - 1, 0), min(x + 2, w)):
                    if filled[yy, xx] == 1:
                        count += 1
            if count == 0:
                continue
            grew += 1
            for c in range(nc):
                values[y, x, c] = 0.0
            for yy in range(max(y - 1, 0), min(y + 2, h)):
                for xx in range(max(x - 1, 0), min(x + 2, w)):
                    if filled[yy, xx] == 1:
                        for c in range(nc):
                            values[y, x, c] += values[yy, xx, c]
            for c in range(nc):
                values[y, x, c] /= count
            filled[y, x] = 2
    return grew


@njit(cache=True, nogil=True)
def commit_ring(filled, y0, y1):  # pragma: no cover - compiled
    """Texels marked 2 by ``dilate_ring`` become filled (1), rows [y0, y1)."""
    for y in range(y0, y1):
        for x in range(filled.shape[1]):
            if filled[y, x] == 2:
                filled[y, x] = 1


@njit(cache=True, nogil=True)
def pull(values, weight, coarse, coarse_weight, y0, y1):  # pragma: no cover - compiled
    """One pull step for coarse rows [y0, y1): the weight-averaged 2x2 reduction of
    values (h, w, c) with weights (h, w) into coarse (ceil(h/2), ceil(w/2), c) and
    coarse_weight (clipped to 1); texels past an odd edge count with weight 0."""
    h, w, nc = values.shape
    for y in range(y0, y1):
        for x in range(coarse.shape[1]):
            total = 0.0
            for c in range(nc):
                coarse[y, x, c] = 0.0
            for yy in range(2 * y, min(2 * y + 2, h)):
                for xx in range(2 * x, min(2 * x + 2, w)):
                    wt = weight[yy, xx]
                    if wt > 0.0:
                        total += wt
                        for c in range(nc):
                            coarse[y, x, c] += wt * values[yy, xx, c]
            if total > 0.0:
                for c in range(nc):
                    coarse[y, x, c] /= total
            coarse_weight[y, x] = min(total, 1.0)


@njit(cache=True, nogil=True)
def push(values, weight, coarse, y0, y1):  # pragma: no cover - compiled
    """One push step for rows [y0, y1), in place: values = values w + up(coarse) (1 -
    w), up = nearest-neighbour 2x upsampling; values (h, w, c), weight (h, w). Texels of
    weight 1 are not touched."""
    w_ = values.shape[1]
    nc = values.shape[2]
    for y in range(y0, y1):
        for x in range(w_):
            wt = weight[y, x]
            if wt >= 1.0:
                continue
            for c in range(nc):
                values[y, x, c] = values[y, x, c] * wt + coarse[y // 2, x // 2, c] * (1.0 - wt)


@njit(cache=True, nogil=True)
def unit_rows(v, out, y0, y1):  # pragma: no cover - compiled
    """Unit vectors along v (h, w, 3) float32 into out (h, w, 3), rows [y0, y1); +z
    where v is zero."""
    for y in range(y0, y1):
        for x in range(v.shape[1]):
            a, b, c = v[y, x, 0], v[y, x, 1], v[y, x, 2]
            length = np.sqrt(a * a + b * b + c * c)
            if length > 1e-12:
                inv = np.float32(1.0) / length
                out[y, x, 0], out[y, x, 1], out[y, x, 2] = a * inv, b * inv, c * inv
            else:
                out[y, x, 0], out[y, x, 1], out[y, x, 2] = 0.0, 0.0, 1.0


@njit(cache=True, nogil=True)
def expand_spans(face, j, first, length, at0, step, res, tile, texel_out, face_out, bary_out,
                 band_start):  # pragma: no cover - compiled
    """The samples of UV row spans (``uv_raster.triangle_spans``, sorted by row and first column)
    in texel-tile order, in one pass: span r covers texels (j, first .. first + length
    - 1) of face r, its barycentrics (b1, b2) start at at0[r] (float64, exact) and step
    by step[r] per column, in float32.

    Samples are grouped by ``tile`` x ``tile`` texel tiles: bands of ``tile`` rows
    bottom to top, tiles left to right within a band, scanline order within a tile.
    Writes texel_out, face_out (k,) int32, bary_out (k, 3) float32 = (1 - b1 - b2,
    b1, b2) and band_start (bands + 1,) int64, the first sample of each band.
    """
    across = bands = (res + tile - 1) // tile  # a square grid of tiles
    start = np.zeros(bands * across + 1, np.int64)
    for r in range(face.shape[0]):
        if length[r] <= 0:
            continue
        base = (j[r] // tile) * across
        c0, c1 = first[r], first[r] + length[r] - 1
        for tc in range(c0 // tile, c1 // tile + 1):
            start[base + tc + 1] += min(c1, tc * tile + tile - 1) - max(c0, tc * tile) + 1
    for key in range(1, start.shape[0]):
        start[key] += start[key - 1]
    for b in range(bands + 1):
        band_start[b] = start[b * across]
    for r in range(face.shape[0]):
        row = j[r] * res
        base = (j[r] // tile) * across
        a1, a2 = np.float32(at0[r, 0]), np.float32(at0[r, 1])
        s1, s2 = np.float32(step[r, 0]), np.float32(step[r, 1])
        f = face[r]
        for c in range(length[r]):
            x = first[r] + c
            key = base + x // tile
            i = start[key]
            start[key] = i + 1
            kc = np.float32(c)
            b1 = a1 + s1 * kc
            b2 = a2 + s2 * kc
            texel_out[i] = row + x
            face_out[i] = f
            bary_out[i, 0] = np.float32(1.0) - b1 - b2
            bary_out[i, 1] = b1
            bary_out[i, 2] = b2


def warm_up() -> None:
    """Load every kernel (from the on-disk cache, or compile it) by calling it once on
    tiny arrays of the dtypes and layouts the baker passes; the baker does this while
    the BVH builds, so loading overlaps the build (the ray kernels have their own:
    ``geometry.ray_kernels.warm_up``)."""
    f4, k = np.float32, 2
    W = np.zeros((1, 3, 10), f4)
    face32, face64 = np.zeros(k, np.int32), np.zeros(k, np.int64)
    v3 = [np.zeros((k, 3), f4) for _ in range(6)]
    interpolate(W, face32, v3[0], v3[1], v3[2], np.zeros((k, 4), f4))
    fragment_frames(v3[0], np.ones((k, 4), f4), v3[1], v3[2], v3[3])
    out = np.zeros((k, 4), f4)
    one = np.zeros(k, f4)
    wide = np.zeros((k, 8), f4)  # the baker's channels: normals and colour are column views
    for colour, source in ((np.zeros((0, 4), f4), empty_colour_source()), (wide[:, 4:8], _one_texel_source())):
        shade_hits(np.zeros((1, 3, 3), f4), face64, one, one, v3[0], v3[1], v3[2], v3[3], wide[:, 0:3], face32,
                   np.zeros(1, f4), source, colour)
    span = np.zeros(1, np.int64)
    texel_means(face32, out, span, span + k, 0, 1, np.zeros((k, 4), f4), np.zeros(k, f4))
    through_rays(v3[0], v3[1], np.ones(k, f4), f4(1.0), v3[4], v3[5])
    cage_rays(np.zeros((1, 3, 3), f4), face32, v3[0], v3[1], f4(1.0), v3[4], v3[5])
    cage_hits(v3[0], v3[1], one, face64, v3[2], v3[3], v3[5], v3[4], one.copy(), np.zeros(k, bool))
    settle_through_hits(one, face64, one, one, np.ones(k, f4), f4(1.0), face64.copy(), one.copy(), one.copy(),
                        one.copy(), np.zeros(k, np.int64))
    img, weight = np.zeros((2, 2, 4), f4), np.ones((2, 2), f4)
    state = np.ones((2, 2), np.uint8)
    dilate_ring(img, state, 0, 2)
    commit_ring(state, 0, 2)
    pull(img, weight, np.zeros((1, 1, 4), f4), np.zeros((1, 1), f4), 0, 1)
    push(img, weight, np.zeros((1, 1, 4), f4), 0, 2)
    unit_rows(img[..., 0:3], np.zeros((2, 2, 3), f4), 0, 2)
    _warm_up_colour(f4, k)


def empty_colour_source():
    """The ``source`` tuple of a bake without colour (no rows): the dtypes and ranks of
    ``bake.colour.ColourSource.arrays``, so one compiled ``shade_hits`` serves both."""
    f4, i8 = np.float32, np.int64
    return (np.zeros((1, 8), f4), np.zeros((0, 3, 4), f4), np.ones((1, 4), f4), np.zeros((1, 2), i8),
            np.zeros((1, 3), i8), np.zeros(1, np.uint32), np.ones(256, f4))


def _warm_up_colour(f4, k) -> None:
    """Load the colour source's loops and the colour-only form of :func:`shade_hits`
    (``bake.colour.ColourSource.lookup_at``) once on tiny arrays of their dtypes."""
    V, F = np.eye(3), np.array([[0, 1, 2]], np.int64)
    face_uv_density(V, F, np.eye(3)[:, :2].copy(), F, np.zeros(1, f4), np.zeros((1, 8), f4))
    halve_srgb8(np.zeros((2, 2, 4), np.uint8), np.ones(256, f4), np.zeros((1, 1, 4), f4))
    encode_srgb8(np.zeros((1, 4), f4), np.ones(255, f4), np.zeros(2, np.uint8), np.zeros((1, 4), np.uint8))
    rows = np.zeros((0, 3), f4)
    shade_hits(np.zeros((0, 3, 3), f4), np.zeros(k, np.int64), np.zeros(k, f4), np.zeros(k, f4), rows, rows, rows,
               rows, rows, np.zeros(k, np.int32), np.zeros(1, f4), _one_texel_source(), np.zeros((k, 4), f4))


def _one_texel_source():
    """A colour ``source`` of one face with a one-texel texture and vertex colours."""
    f4, i8 = np.float32, np.int64
    return (np.zeros((1, 8), f4), np.ones((1, 3, 4), f4), np.ones((1, 4), f4), np.array([[0, 1]], i8),
            np.array([[0, 1, 1]], i8), np.full(1, 0xFFFFFFFF, np.uint32), np.ones(256, f4))


@njit(cache=True, nogil=True)
def face_uv_density(V, F, UV, FUV, log_texels, face_data):  # pragma: no cover - compiled
    """Per-corner UVs and level-0 texels per world area of every face, in one pass.

    V (n, 3), F (m, 3), UV (k, 2), FUV (m, 3); log_texels (n_mat,) float32 log2 of each
    material's level-0 texel count; face_data (m, 8) float32 with the material in
    column 7. Writes face_data[:, 0:6] the corners' (u, v) and face_data[:, 6] log2 of
    UV area per world area x the texel count (-inf on faces of zero UV or world area).
    """
    for f in range(F.shape[0]):
        a, b, c = F[f, 0], F[f, 1], F[f, 2]
        e1x, e1y, e1z = V[b, 0] - V[a, 0], V[b, 1] - V[a, 1], V[b, 2] - V[a, 2]
        e2x, e2y, e2z = V[c, 0] - V[a, 0], V[c, 1] - V[a, 1], V[c, 2] - V[a, 2]
        x, y, z = e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x
        world = 0.5 * np.sqrt(x * x + y * y + z * z)
        p, q, r = FUV[f, 0], FUV[f, 1], FUV[f, 2]
        for j in range(2):
            face_data[f, j] = UV[p, j]
            face_data[f, 2 + j] = UV[q, j]
            face_data[f, 4 + j] = UV[r, j]
        uv = 0.5 * abs((UV[q, 0] - UV[p, 0]) * (UV[r, 1] - UV[p, 1]) - (UV[q, 1] - UV[p, 1]) * (UV[r, 0] - UV[p, 0]))
        density = uv / world if world > 0.0 else 0.0
        face_data[f, 6] = np.log2(density) + log_texels[int(face_data[f, 7])]


@njit(cache=True, nogil=True)
def halve_srgb8(src, decode, dst):  # pragma: no cover - compiled
    """2 x 2 box means in linear light of an sRGB RGBA8 image src (h, w, 4) (alpha
    linear; odd sizes repeat the last row or column) into dst ((h + 1) // 2,
    (w + 1) // 2, 4) float32 linear."""
    h, w = src.shape[0], src.shape[1]
    for y in range(dst.shape[0]):
        y0, y1 = 2 * y, min(2 * y + 1, h - 1)
        for x in range(dst.shape[1]):
            x0, x1 = 2 * x, min(2 * x + 1, w - 1)
            for c in range(3):
                dst[y, x, c] = 0.25 * (decode[src[y0, x0, c]] + decode[src[y0, x1, c]]
                                       + decode[src[y1, x0, c]] + decode[src[y1, x1, c]])
            dst[y, x, 3] = (np.float32(src[y0, x0, 3]) + np.float32(src[y0, x1, 3]) + np.float32(src[y1, x0, 3])
                            + np.float32(src[y1, x1, 3])) * np.float32(0.25 / 255.0)


@njit(cache=True, nogil=True)
def encode_srgb8(linear, thresholds, start, out):  # pragma: no cover - compiled
    """Linear RGBA (k, 4) float32 -> sRGB RGBA8 (k, 4) uint8 (alpha linear), rounded:
    the code of a value is the number of ``thresholds`` (255,) (the linear values half
    way between codes) it reaches: ``start`` (B + 1,) uint8 the code of the lower end of
    each of B equal buckets of [0, 1] (``io.srgb.LINEAR_TO_SRGB8_START``, at most one
    threshold per bucket), then one step up if the value reaches the next threshold."""
    buckets = np.float32(start.shape[0] - 1)
    for i in range(linear.shape[0]):
        for c in range(3):
            x = linear[i, c]
            if not x > 0.0:  # also NaN
                out[i, c] = 0
            elif x >= 1.0:
                out[i, c] = 255
            else:
                code = int(start[int(x * buckets)])  # x * 2^n: exact, so x is in its bucket
                while code < 255 and thresholds[code] <= x:
                    code += 1
                out[i, c] = code
        out[i, 3] = int(min(max(linear[i, 3], 0.0), 1.0) * 255.0 + 0.5)
