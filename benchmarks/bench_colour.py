"""The colour pipeline's goals, each against a peer measured in the same run.

1. Colour fidelity against analytic truth: a displaced plane (``data_gen.colour``) whose
   colour is known in closed form, carried as vertex colours and as a texture, baked
   onto the flat 2-triangle square; the reference is each texel's area average in linear
   light. CIEDE2000 (mean, p99) of our ``basecolor`` map and of pymeshlab's
   ``transfer_attributes_to_texture_per_vertex`` ('Vertex Color' / 'Texture Color'), same
   meshes, same resolution, and both times.
2. Cost: baking ``basecolor`` with ``normal`` against the normal map alone (same LOD,
   same rays; best of three each, interleaved), wall and CPU time; and the one-time
   cost of a texture's mip pyramid (``bake.colour.texture_levels``: built by the first
   bake that reads the texture and kept with it), with the ratios a first bake gets.
3. FLIP on pymeshlab's samples (``bunny10k_textured.obj`` + ``TextureDouble_A.png``,
   ``colored_airplane.ply``) and a textured glTF asset made here (``brick_sphere`` written
   as GLB by trimesh), all read by ``io.read.load_mesh``: FLIP of the LOD + base colour + normal map against
   the textured original, divided by the FLIP of the LOD carrying the colour only per
   vertex (goal <= 0.4).

Run: ``.venv/bin/python benchmarks/bench_colour.py [--quick]`` (--quick: smaller sizes).
Timings are wall-clock on a shared machine: read the ratios, not the seconds.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from small_lods import sample_dir  # noqa: E402

from data_gen.analytic import flat_plane  # noqa: E402
from data_gen.colour import brick_sphere, coloured_plane, texel_truth  # noqa: E402
from meshlab_vis.bake.colour import texture_levels  # noqa: E402
from meshlab_vis.bake.maps import bake_maps  # noqa: E402
from meshlab_vis.defaults import COLOUR  # noqa: E402
from meshlab_vis.geometry.normals import vertex_normals  # noqa: E402
from meshlab_vis.geometry.tangents import compute_tangents  # noqa: E402
from meshlab_vis.io.obj import save_obj  # noqa: E402
from meshlab_vis.io.read import load_mesh  # noqa: E402
from meshlab_vis.io.srgb import linear_to_srgb  # noqa: E402
from meshlab_vis.mesh import Mesh  # noqa: E402
from meshlab_vis.pipeline.demo import run_demo  # noqa: E402
from meshlab_vis.pipeline.options import Options  # noqa: E402
from meshlab_vis.pipeline.stages import build_lod  # noqa: E402
from meshlab_vis.progress import Progress  # noqa: E402


def write_glb_asset(mesh: Mesh, path: str | os.PathLike) -> Path:
    """``mesh`` (one textured material, per-corner UVs) as a glTF binary asset written by
    trimesh: vertices split where UVs are (as glTF stores them), the texture as its
    ``baseColorTexture``."""
    import trimesh
    from PIL import Image

    corners = mesh.F.ravel()
    V = mesh.V[corners]
    uv = mesh.UV[mesh.FUV.ravel()]
    key = np.column_stack([corners, mesh.FUV.ravel()])
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    material = trimesh.visual.material.PBRMaterial(
        baseColorTexture=Image.fromarray(mesh.materials[0].texture), metallicFactor=0.0, roughnessFactor=0.7)
    tm = trimesh.Trimesh(V[first], inverse.reshape(-1, 3), process=False,
                         visual=trimesh.visual.TextureVisuals(uv=uv[first], material=material))
    path = Path(path)
    path.write_bytes(trimesh.exchange.gltf.export_glb(tm))
    return path


def delta_e(srgb_image: np.ndarray, truth_linear: np.ndarray) -> np.ndarray:
    """Per-texel CIEDE2000 of an 8-bit sRGB image (res, res, 3) in [0, 1] indexed [y, x]
    (v up) against linear truth."""
    from skimage.color import deltaE_ciede2000, rgb2lab

    return deltaE_ciede2000(rgb2lab(srgb_image), rgb2lab(linear_to_srgb(truth_linear)))


def pymeshlab_transfer(high, low, res: int, attribute: str, folder: Path) -> tuple[np.ndarray, float]:
    """pymeshlab's closest-point transfer of ``high``'s colour onto ``low``'s wedge UVs:
    the texture (res, res, 3) sRGB in [0, 1] indexed [y, x] with v up, and its seconds."""
    import imageio.v3 as iio
    import pymeshlab

    ms = pymeshlab.MeshSet()
    if attribute == "Vertex Color":
        ms.add_mesh(pymeshlab.Mesh(high.V, high.F.astype(np.int32), v_color_matrix=high.colors.astype(np.float64)))
    else:  # through files: pymeshlab reads a texture only with its mesh
        iio.imwrite(folder / "source.png", high.materials[0].texture[..., :3])
        save_obj(high, folder / "source.obj", mtllib="source.mtl", material="source")
        (folder / "source.mtl").write_text("newmtl source\nKd 1 1 1\nmap_Kd source.png\n")
        ms.load_new_mesh(str(folder / "source.obj"))
    uv = low.UV[low.FUV].reshape(-1, 2)
    ms.add_mesh(pymeshlab.Mesh(low.V, low.F.astype(np.int32), w_tex_coords_matrix=uv))
    start = time.perf_counter()
    ms.transfer_attributes_to_texture_per_vertex(sourcemesh=0, targetmesh=1, attributeenum=attribute,
                                                 upperbound=pymeshlab.PercentageValue(5.0),
                                                 textname="transfer.png", textw=res, texth=res, pullpush=True)
    seconds = time.perf_counter() - start
    ms.current_mesh().texture(0).save(str(folder / "transfer.png"))
    image = iio.imread(folder / "transfer.png")[..., :3] / 255.0
    return np.flipud(image), seconds


def fidelity(quick: bool) -> list[dict]:
    n, res, tex = (256, 256, 1024) if quick else (1000, 512, 2048)
    low = compute_tangents(flat_plane(1))
    truth = texel_truth(res)
    rows = []
    for source, attribute in (("vertex", "Vertex Color"), ("texture", "Texture Color")):
        high = coloured_plane(n, source=source, texture_res=tex)
        start = time.perf_counter()
        ours = bake_maps(high, low, res=res, samples=4, cage=0.1, basecolor=True, object_space=False)
        ours_s = time.perf_counter() - start
        ours_img = np.round(linear_to_srgb(ours.basecolor[..., :3]) * 255) / 255
        with tempfile.TemporaryDirectory() as tmp:
            peer_img, peer_s = pymeshlab_transfer(high, low, res, attribute, Path(tmp))
        for who, image, seconds in (("meshlab_vis", ours_img, ours_s), ("pymeshlab", peer_img, peer_s)):
            de = delta_e(image, truth)
            rows.append({"source": source, "who": who, "mean": float(de.mean()), "p99": float(np.percentile(de, 99)),
                         "seconds": seconds, "faces": high.n_faces, "res": res})
    print(f"\n1. colour fidelity: {rows[0]['faces']:,}-triangle coloured plane -> 2 triangles at {res}^2, "
          "CIEDE2000 against each texel's linear-light area average")
    print(f"   {'source':8} {'who':12} {'mean':>7} {'p99':>7} {'seconds':>8}")
    for r in rows:
        print(f"   {r['source']:8} {r['who']:12} {r['mean']:7.3f} {r['p99']:7.3f} {r['seconds']:8.2f}")
    for source in ("vertex", "texture"):
        ours = next(r for r in rows if r["source"] == source and r["who"] == "meshlab_vis")
        ok = ours["mean"] <= COLOUR.goal_mean_de and ours["p99"] <= COLOUR.goal_p99_de
        print(f"   {source}: goal mean <= {COLOUR.goal_mean_de}, p99 <= {COLOUR.goal_p99_de}: "
              f"{'met' if ok else 'NOT met'}")
    return rows


def bake_cost(quick: bool) -> list[dict]:
    cases = [("bunny10k_textured", load_mesh(sample_dir() / "bunny10k_textured.obj"), 1024),
             ("coloured plane", coloured_plane(256 if quick else 700, source="texture", texture_res=2048), 1024)]
    rows = []
    print("\n2. cost of the base colour: bake normal + basecolor vs normal alone (same LOD, best of 3)")
    for name, high, res in cases:
        high = high.replace(N=vertex_normals(high.V, high.F))
        lod = build_lod(high, Options(faces=500, res=res, samples=4))
        times, cpu = {False: [], True: []}, {False: [], True: []}
        for _ in range(3):
            for colour in (False, True):
                c0 = time.process_time()
                r = bake_maps(high, lod.low, res=res, samples=4, cage=lod.bake.stats["cage"], basecolor=colour,
                              object_space=False)
                times[colour].append(r.stats["time_s"])
                cpu[colour].append(time.process_time() - c0)
        # The mip pyramid of a texture is built by its first bake (or lookup) and kept
        # with it: timed here on fresh copies, what a first bake adds once.
        copies = [m.texture.copy() for m in high.materials if m.texture is not None]
        t0, c0 = time.perf_counter(), time.process_time()
        for texture in copies:
            texture_levels(texture)
        pyramid_s, pyramid_cpu = time.perf_counter() - t0, time.process_time() - c0
        ratio = min(times[True]) / min(times[False])
        cpu_ratio = min(cpu[True]) / min(cpu[False])
        rows.append({"case": name, "normal_s": min(times[False]), "both_s": min(times[True]), "ratio": ratio,
                     "cpu_ratio": cpu_ratio, "pyramid_s": pyramid_s})
        print(f"   {name:20} normal {min(times[False]):.3f} s, normal + basecolor {min(times[True]):.3f} s: "
              f"ratio {ratio:.3f}, CPU-time ratio {cpu_ratio:.3f} (goal <= {COLOUR.goal_time_ratio}: "
              f"{'met' if max(ratio, cpu_ratio) <= COLOUR.goal_time_ratio else 'NOT met'})")
        print(f"   {'':20} texture pyramid, built once per texture: {pyramid_s:.3f} s; a first bake with it: "
              f"ratio {(min(times[True]) + pyramid_s) / min(times[False]):.3f}, "
              f"CPU-time ratio {(min(cpu[True]) + pyramid_cpu) / min(cpu[False]):.3f}")
    return rows


def flip_goal(quick: bool) -> list[dict]:
    with tempfile.TemporaryDirectory() as tmp:
        asset = load_mesh(write_glb_asset(brick_sphere(), Path(tmp) / "brick_sphere.glb"))
    cases = [("bunny10k_textured.obj", load_mesh(sample_dir() / "bunny10k_textured.obj")),
             ("colored_airplane.ply", load_mesh(sample_dir() / "colored_airplane.ply")),
             ("brick_sphere.glb", asset)]
    size, res = (256, 512) if quick else (512, 1024)
    print(f"\n3. FLIP, 500-face LODs, {res}^2 maps, {size}^2 views: mapped = LOD + base colour + normal map, "
          "vertex = LOD with colour per vertex")
    rows = []
    for name, high in cases:
        options = Options(faces=500, res=res, view_size=size, frame_repeats=1, basecolor=True)
        m = run_demo(high, Path(name), options, Progress(stream=None)).metrics
        rows.append({"input": name, **{k: m["flip"][k] for k in m["flip"]}, "ratio": m["flip_ratio"]})
        print(f"   {name:24} FLIP vertex {m['flip']['vertex']:.4f}, basecolor {m['flip']['basecolor']:.4f}, "
              f"mapped {m['flip']['mapped']:.4f}: ratio {m['flip_ratio']:.3f} (goal <= {COLOUR.goal_flip_ratio}: "
              f"{'met' if m['flip_ratio'] <= COLOUR.goal_flip_ratio else 'NOT met'})")
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="smaller meshes and maps")
    parser.add_argument("--only", choices=("fidelity", "cost", "flip"), help="run one part")
    args = parser.parse_args()
    parts = {"fidelity": fidelity, "cost": bake_cost, "flip": flip_goal}
    for name, part in parts.items():
        if args.only in (None, name):
            part(args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
