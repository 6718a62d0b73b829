"""The headline pipeline per input size, and the simplify stage beside other simplifiers on
the same input in the same run.

Sizes are the default model's recipe at 2, 3 (the default, 3.6M) and 4 Loop subdivisions
(0.9M, 3.6M, 14.4M triangles). Each size runs in its own process (so its peak memory is
its own): it builds the model (time printed, outside the figures), runs the demo (every
stage, the report written to a temporary folder) and prints the stage times, the wall
time, the demo's peak resident memory (the process's peak reset after the model's build,
which is printed apart: on 14.4M the build peaks near 4.5 GB) and the simplify stage's
memory per input triangle
(resident memory sampled every 20 ms during the stage, above what it started at). Then
the same input goes through the peers, one after the other, each with the Hausdorff
distance of its LOD (% of the bounding-box diagonal, the same measure as the stage's):

- ``ours``: :func:`meshlab_vis.geometry.simplify.simplify` (what the stage ran);
- ``previous``: the staged path before the candidates (fast-simplification to 50k faces,
  then QEC without topology preservation, planar quadrics, quality 0.5);
- ``meshoptimizer``: its ``simplify`` in one call to the target;
- ``meshlib``: MeshLib's ``decimateMesh`` in 2 parallel parts (``pip install meshlib``;
  skipped with a note if missing);
- ``qec``: pymeshlab's single-pass quadric edge collapse (topology and normals kept), up
  to 3.6M faces only (85-200 s on 3.6M).

Run: ``.venv/bin/python benchmarks/bench_pipeline.py [--faces 500] [--sizes 2 3 4]
[--skip-qec] [--repeat 1]``. The machine's load average is printed: on a shared machine
read the ratios to the peers, not the seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_bytes() -> int:
    """This process' resident memory now."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE


def reset_peak_rss() -> bool:
    """Start this process' peak resident memory (``VmHWM``) afresh from what it holds
    now (Linux: ``/proc/self/clear_refs``); False where that is not possible."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def peak_rss_bytes() -> int:
    """This process' peak resident memory since its start or :func:`reset_peak_rss`."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


class RssSampler:
    """The largest resident memory seen while the ``with`` block ran (every 20 ms)."""

    def __enter__(self):
        self.start = self.peak = rss_bytes()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def _run(self):
        while not self._stop.wait(0.02):
            self.peak = max(self.peak, rss_bytes())

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, rss_bytes())


def peer_runs(high, faces: int, with_qec: bool) -> dict:
    """name -> (seconds, V, F) for every peer simplifier on ``high``, and the stage's own
    simplifier run alone like them (``ours alone``: in the demo the stage shares the
    cores with the original's view, the BVH and the k-d tree built beside it)."""
    from meshlab_vis.geometry.simplify import fast_quadric, quadric_collapse, simplify

    def ours_alone():
        low = simplify(high, faces=faces).mesh
        return low.V, low.F

    def previous():
        V, F = fast_quadric(high.V, high.F, 50_000)
        return quadric_collapse(V, F, faces, qualitythr=0.5, preservetopology=False, planarquadric=True)

    def meshoptimizer_simplify():
        import meshoptimizer

        idx = np.ascontiguousarray(high.F, np.uint32).ravel()
        out = np.empty_like(idx)
        n = meshoptimizer.simplify(out, idx, np.ascontiguousarray(high.V, np.float32),
                                   target_index_count=3 * faces, target_error=1.0)
        used, F = np.unique(out[:n], return_inverse=True)
        return high.V[used], F.reshape(-1, 3)

    def meshlib_decimate():
        # MeshLib's TBB aborts in a process whose TBB Embree already started: run it in
        # a fresh interpreter on a copy of the mesh.
        with tempfile.TemporaryDirectory() as tmp:
            np.savez(Path(tmp) / "in.npz", V=high.V, F=high.F)
            done = subprocess.run([sys.executable, __file__, "--meshlib-peer", tmp, "--faces", str(faces)],
                                  capture_output=True, text=True)
            if done.returncode != 0:
                raise ImportError(done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "failed")
            out = np.load(Path(tmp) / "out.npz")
            return out["V"], out["F"], float(out["seconds"])

    runs = {"ours alone": ours_alone, "previous": previous, "meshoptimizer": meshoptimizer_simplify,
            "meshlib": meshlib_decimate}
    if with_qec:
        runs["qec"] = lambda: quadric_collapse(high.V, high.F, faces)
    out = {}
    for name, run in runs.items():
        start = time.perf_counter()
        try:
            made = run()
        except ImportError as exc:
            print(f"    {name}: skipped ({exc})", file=sys.stderr, flush=True)
            continue
        seconds = made[2] if len(made) == 3 else time.perf_counter() - start
        out[name] = (seconds, made[0], made[1])
    return out


def meshlib_peer(folder: str, faces: int) -> None:
    """MeshLib's parallel ``decimateMesh`` (2 parts) on ``folder/in.npz`` -> ``out.npz``
    (its time covers the decimation and the conversions, not the interpreter start)."""
    import meshlib.mrmeshnumpy as mn
    import meshlib.mrmeshpy as mr

    data = np.load(Path(folder) / "in.npz")
    start = time.perf_counter()
    mesh = mn.meshFromFacesVerts(np.ascontiguousarray(data["F"], np.int32), np.ascontiguousarray(data["V"], np.float32))
    s = mr.DecimateSettings()
    s.strategy = mr.DecimateStrategy.MinimizeError
    s.maxError = 1e30
    s.maxDeletedFaces = int(data["F"].shape[0]) - faces
    s.subdivideParts = 2
    s.packMesh = True
    mr.decimateMesh(mesh, s)
    V = np.asarray(mn.getNumpyVerts(mesh), np.float64)
    F = np.asarray(mn.getNumpyFaces(mesh.topology), np.int64)
    np.savez(Path(folder) / "out.npz", V=V, F=F, seconds=time.perf_counter() - start)


def worker(subdivisions: int, faces: int, with_qec: bool) -> dict:
    """One input size, in this process: the model, the demo, the peers."""
    from data_gen.default_model import SUBDIVISIONS, build_default_model, default_model
    from meshlab_vis.geometry.distance import hausdorff
    from meshlab_vis.mesh import as_mesh
    from meshlab_vis.pipeline.demo import run_demo
    from meshlab_vis.pipeline.options import Options
    from meshlab_vis.progress import Progress
    from meshlab_vis.report.demo import write_demo

    start = time.perf_counter()
    if subdivisions == SUBDIVISIONS:
        high, path = default_model()
    else:
        high, path = build_default_model(subdivisions=subdivisions), Path("default-model")
    build_s = time.perf_counter() - start
    build_peak = peak_rss_bytes()
    # The demo's peak is its own: the model's build (outside the figures) peaks higher
    # than the demo on the largest input.
    import gc

    gc.collect()
    rss_model = rss_bytes()
    reset_peak_rss()
    progress = Progress(stream=None)
    sampler = RssSampler()
    original_stage = progress.stage

    def stage(name, *a, **k):  # sample memory inside the simplify stage only
        ctx = original_stage(name, *a, **k)
        return _Both(ctx, sampler) if name == "simplify" else ctx

    progress.stage = stage
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        result = run_demo(high, path, Options(faces=faces), progress)
        with progress.stage("write"):
            write_demo(result, Path(tmp) / "demo")
    wall = time.perf_counter() - start
    peak = peak_rss_bytes()
    m = result.metrics
    diag = high.bbox_diagonal()
    ours_h = result.lod.hausdorff
    rows = {"ours": (progress.timings["simplify"], 100 * ours_h.max / diag, 100 * ours_h.mean / diag,
                     result.lod.low.n_faces)}
    for name, (seconds, V, F) in peer_runs(high, faces, with_qec).items():
        h = hausdorff(high, as_mesh(V, F))
        rows[name] = (seconds, 100 * h.max / diag, 100 * h.mean / diag, int(F.shape[0]))
    return {
        "faces": high.n_faces, "build_s": build_s, "timings": dict(progress.timings), "wall_s": wall,
        "peak_gb": peak / 1e9, "model_gb": rss_model / 1e9, "build_peak_gb": build_peak / 1e9,
        "simplify_bytes_per_triangle": (sampler.peak - sampler.start) / high.n_faces,
        "flip_ratio": m["flip_ratio_mapped_to_low"], "simplify": rows,
    }


class _Both:
    """Enter two context managers as one."""

    def __init__(self, a, b):
        self.a, self.b = a, b

    def __enter__(self):
        self.b.__enter__()
        return self.a.__enter__()

    def __exit__(self, *exc):
        try:
            return self.a.__exit__(*exc)
        finally:
            self.b.__exit__(*exc)


def report(r: dict) -> None:
    print(f"== {r['faces']:,} triangles (model build {r['build_s']:.1f} s and {r['build_peak_gb']:.2f} GB peak, "
          "outside the figures)")
    for name, seconds in r["timings"].items():
        print(f"  {name:<10s} {seconds:7.2f} s")
    print(f"  {'wall':<10s} {r['wall_s']:7.2f} s   peak memory {r['peak_gb']:.2f} GB (model loaded: "
          f"{r['model_gb']:.2f} GB); simplify stage {r['simplify_bytes_per_triangle']:.0f} bytes per input "
          f"triangle above its start; FLIP ratio {r['flip_ratio']:.3f}")
    ours = r["simplify"]["ours"]
    print(f"  simplify -> {ours[3]} faces     time      ratio  Hausdorff max   mean (% of diagonal)")
    for name, (seconds, hmax, hmean, faces) in r["simplify"].items():
        print(f"    {name:<14s} {seconds:8.2f} s  {seconds / ours[0]:6.2f}x  {hmax:8.3f}  {hmean:8.4f}   "
              f"({faces} faces)")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--faces", type=int, default=500)
    parser.add_argument("--sizes", type=int, nargs="*", default=[2, 3, 4],
                        help="Loop subdivisions of the default recipe (2: 0.9M, 3: 3.6M, 4: 14.4M)")
    parser.add_argument("--skip-qec", action="store_true", help="no single-pass QEC (85-200 s on 3.6M)")
    parser.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--meshlib-peer", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.meshlib_peer:
        meshlib_peer(args.meshlib_peer, args.faces)
        return
    if args.worker is not None:
        np.seterr(all="ignore")
        print(json.dumps(worker(args.worker, args.faces, with_qec=not args.skip_qec and args.worker <= 3)))
        return
    print(f"== meshlab-vis demo per input size, {args.faces} faces; load average {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} cores")
    for k in args.sizes:
        cmd = [sys.executable, __file__, "--worker", str(k), "--faces", str(args.faces)]
        if args.skip_qec:
            cmd.append("--skip-qec")
        done = subprocess.run(cmd, capture_output=True, text=True,
                              env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent.parent)})
        if done.returncode != 0:
            print(f"== subdivisions {k}: failed\n{done.stderr[-2000:]}", flush=True)
            continue
        for line in done.stderr.splitlines():
            if "skipped" in line:
                print(line)
        report(json.loads(done.stdout.strip().splitlines()[-1]))
        print(f"  load average {os.getloadavg()[0]:.1f}", flush=True)


if __name__ == "__main__":
    main()
