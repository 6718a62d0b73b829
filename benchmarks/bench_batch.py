"""``meshlab-vis batch`` on a 16-run grid (4 inputs x 4 face counts, 512² maps, 512² views),
measured in one run against its peers:

* 2 workers against 1 worker (goal: speed-up >= 1.7);
* 1 worker against the same 16 runs one after the other in a single plain process (the
  same load-once-per-input, the same stage chain and the same run folders, no Dask; goal:
  the batch adds <= 10%);
* the command killed mid-grid (SIGKILL, after a few runs finished), then ``--resume``:
  it must compute only the runs that had not finished (at most the runs in flight at the
  kill, one per worker, had started).

Every configuration runs as a fresh process (interpreter start, imports and, for the
batch, the cluster included), so the ratios compare whole commands. The machine's load
(``os.getloadavg``) is printed beside each: on a shared machine the ratios move with it.

Inputs (written to a temporary folder as PLY): the Stanford bunny shipped with pymeshlab
(56k faces), two displaced spheres (82k faces) and a displaced plane (100k faces);
``--big`` uses 327k-face spheres and a 200k-face plane instead.

Run: ``python benchmarks/bench_batch.py [--big] [--native-threads 1] [--keep DIR]`` (about 5
minutes on an idle 2-core machine). ``--native-threads 1`` runs every configuration, the
plain process included, with single-threaded numba, BLAS and llvmpipe: the 1-worker batch
then uses one core like each of the two workers.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's package, also in the processes started below

FACES = (250, 500, 1000, 2000)


def write_inputs(folder: Path, big: bool) -> list[Path]:
    import trimesh

    from data_gen import displaced_plane, displaced_sphere
    from data_gen.scenes import bunny

    meshes = {
        "bunny.ply": bunny(),
        "sphere_a.ply": displaced_sphere(subdivisions=7 if big else 6, amplitude=0.02, frequency=6.0)[0],
        "sphere_b.ply": displaced_sphere(subdivisions=7 if big else 6, amplitude=0.04, frequency=11.0)[0],
        "plane.ply": displaced_plane(n=316 if big else 224, amplitude=0.05, waves=4.0)[0],
    }
    paths = []
    for name, mesh in meshes.items():
        trimesh.Trimesh(mesh.V, mesh.F, process=False).export(folder / name)
        paths.append(folder / name)
        print(f"  {name:<14s} {mesh.n_faces:>8,} faces")
    return paths


def spec_text(paths: list[Path]) -> str:
    inputs = ", ".join(f'"{p}"' for p in paths)
    return f"[batch]\ninputs = [{inputs}]\nfaces = {list(FACES)}\nres = [512]\nsamples = [4]\nsize = 512\n"


def plain(spec_path: str, out: str) -> None:
    """The grid's runs one after the other in this process: each input loaded once, then
    its runs through the same task functions and writer as the batch, without Dask."""
    from meshlab_vis.pipeline import batch
    from meshlab_vis.report.batch import write_run

    spec = batch.read_spec(spec_path)
    runs = batch.plan_runs(spec, batch.expand_inputs(spec, default_path=Path))
    loaded = {}
    for run in runs:
        if run.digest not in loaded:
            loaded = {run.digest: batch.load_task(run.input)}  # one input in memory at a time
        row = batch.run_task(loaded[run.digest], None, run, out, write_run)
        assert row["status"] == "ok", row["error"]


#: ``--native-threads``: threads of numba, BLAS and llvmpipe in every process (None: the
#: batch's default, cores / workers, and the libraries' own default in the plain process).
NATIVE_THREADS: int | None = None


def env() -> dict:
    e = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    e["PYTHONPATH"] = str(ROOT) + os.pathsep + e.get("PYTHONPATH", "")
    if NATIVE_THREADS:
        from meshlab_vis.pipeline.batch import worker_environment

        e.update({k: v for k, v in worker_environment(NATIVE_THREADS).items() if k.endswith("_THREADS")})
    return e


def timed(command: list[str], label: str) -> float:
    load = os.getloadavg()[0]
    start = time.perf_counter()
    done = subprocess.run(command, cwd=ROOT, env=env(), capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{label} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    print(f"  {label:<34s} {wall:7.1f} s   (load {load:.1f} -> {os.getloadavg()[0]:.1f})", flush=True)
    return wall


def batch_command(spec: Path, out: Path, workers: int, *extra: str) -> list[str]:
    threads = ("--native-threads", str(NATIVE_THREADS)) if NATIVE_THREADS else ()
    return [sys.executable, "-m", "meshlab_vis.cli", "batch", str(spec), "--out", str(out), "--workers",
            str(workers), "--quiet", *threads, *extra]


def kill_and_resume(spec: Path, out: Path, after: int) -> None:
    """Start the batch on 2 workers, SIGKILL it once ``after`` runs finished, resume."""
    first = subprocess.Popen(batch_command(spec, out, 2), cwd=ROOT, env=env(), stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    while len(list(out.glob("runs/*/row.json"))) < after and first.poll() is None:
        time.sleep(0.05)
    first.send_signal(signal.SIGKILL)
    first.wait()
    time.sleep(5)  # the workers notice their parent is gone and stop
    done = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("runs/*/row.json")}
    wall = timed(batch_command(spec, out, 2, "--resume"), "resume on 2 workers")
    summary = json.loads((out / "batch.json").read_text())
    kept = all((out / "runs" / k / "row.json").stat().st_mtime_ns == t for k, t in done.items())
    missing = summary["runs"] - len(done)
    print(f"  killed with {len(done)} of {summary['runs']} runs finished (at most 2 in flight); resume computed "
          f"{summary['ran']} (goal: the {missing} not finished, no more), kept {summary['skipped']}, finished runs "
          f"untouched: {kept}; {wall:.1f} s")
    print(f"  -> resume recomputed finished runs: {summary['ran'] - missing} (goal 0: at most the runs in flight "
          f"are redone) {'MET' if summary['ran'] == missing and kept else 'NOT MET'}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--big", action="store_true", help="327k-face spheres and a 200k-face plane")
    parser.add_argument("--keep", type=Path, help="keep the inputs and outputs in this folder")
    parser.add_argument("--skip-resume", action="store_true")
    parser.add_argument("--native-threads", type=int, default=None,
                        help="threads of numba, BLAS and llvmpipe in every configuration (default: the batch's "
                             "cores / workers; the plain process's library defaults)")
    parser.add_argument("--plain", nargs=2, metavar=("SPEC", "OUT"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.plain:
        plain(*args.plain)
        return
    global NATIVE_THREADS
    NATIVE_THREADS = args.native_threads

    folder = args.keep or Path(tempfile.mkdtemp(prefix="bench-batch-"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        print(f"== inputs ({os.cpu_count()} cores)")
        spec = folder / "spec.toml"
        spec.write_text(spec_text(write_inputs(folder, args.big)))
        print(f"== 16 runs: faces {list(FACES)}, 512² maps, 4 samples per texel, 512² views")
        t_plain = timed([sys.executable, str(Path(__file__).resolve()), "--plain", str(spec), str(folder / "plain")],
                        "plain process, one run after another")
        t1 = timed(batch_command(spec, folder / "w1", 1), "batch, 1 worker")
        t2 = timed(batch_command(spec, folder / "w2", 2), "batch, 2 workers")
        speedup = t1 / t2
        overhead = t1 / t_plain - 1
        print(f"  -> 2 workers vs 1: speed-up {speedup:.2f} (goal >= 1.7) {'MET' if speedup >= 1.7 else 'NOT MET'}")
        print(f"  -> 1 worker vs plain: {100 * overhead:+.1f}% (goal <= +10%) {'MET' if overhead <= 0.10 else 'NOT MET'}")
        rows = [json.loads(p.read_text()) for p in (folder / "w2").glob("runs/*/row.json")]
        print(f"     (2 workers: sum of the runs' own times {sum(r['time_s'] for r in rows):.1f} s over "
              f"{len(rows)} runs)")
        if not args.skip_resume:
            print("== client killed mid-grid, then --resume")
            kill_and_resume(spec, folder / "resume", after=6)
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
