"""The batch on a real Dask LocalCluster of two worker processes, with no display (the
suite runs under xvfb-run; the workers here see no DISPLAY): rows and the Parquet
schema, a bad input among good ones, one content under two names, a worker killed in
the middle of a run, and the command killed and resumed."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import trimesh

from data_gen import displaced_sphere
from meshlab_vis.pipeline import batch
from meshlab_vis.report.batch import write_results, write_run

ROOT = Path(__file__).resolve().parents[2]
SPEC = """
[batch]
inputs  = [{inputs}]
faces   = {faces}
res     = [128]
samples = {samples}
size    = 128
frames  = 1
"""


def _write_ply(path: Path, amplitude: float) -> None:
    mesh = displaced_sphere(subdivisions=4, amplitude=amplitude)[0]  # 5,120 faces
    trimesh.Trimesh(mesh.V, mesh.F, process=False).export(path)


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    folder = tmp_path_factory.mktemp("meshes")
    _write_ply(folder / "a.ply", 0.02)
    _write_ply(folder / "b.ply", 0.04)
    shutil.copy(folder / "a.ply", folder / "a_renamed.ply")
    (folder / "bad.ply").write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    return folder


@pytest.fixture(scope="module")
def client():
    """Two single-threaded workers that see no display (the environment is restored
    after: Dask sets its thread variables in the process that starts the workers)."""
    from distributed import Client

    saved = dict(os.environ)
    os.environ.pop("DISPLAY", None)
    os.environ.pop("VTK_DEFAULT_OPENGL_WINDOW", None)
    try:
        cluster = batch.start_local_cluster(2, native_threads=1)
        with cluster, Client(cluster) as c:
            yield c
    finally:
        os.environ.clear()
        os.environ.update(saved)


def _spec(folder: Path, inputs, faces=(150, 300), samples=(1,)) -> batch.BatchSpec:
    text = SPEC.format(inputs=", ".join(f'"{i}"' for i in inputs), faces=list(faces), samples=list(samples))
    return batch.parse_spec(text, folder)


def _runs(spec):
    return batch.plan_runs(spec, batch.expand_inputs(spec, default_path=Path))


def test_rows_schema_a_bad_input_and_one_content_under_two_names(client, meshes, tmp_path):
    spec = _spec(meshes, ["a.ply", "a_renamed.ply", "bad.ply"], faces=(150,), samples=(1, 4))
    runs = _runs(spec)
    seen = []
    outcome = batch.run_batch(client, runs, tmp_path, write=write_run, on_row=lambda row, d, t, c: seen.append(d))
    assert seen == list(range(1, 7))
    rows = outcome.rows
    assert [(r["input"], r["faces"], r["samples"]) for r in rows] == [
        (r.input, r.options.faces, r.options.samples) for r in runs]
    # one computation per key: the renamed copy shares a's runs and files
    assert outcome.ran == 4 and outcome.skipped == 0
    a, renamed = rows[0:2], rows[2:4]
    assert [r["key"] for r in a] == [r["key"] for r in renamed] and a[0]["key"] != a[1]["key"]
    assert [r["flip_mapped"] for r in a] == [r["flip_mapped"] for r in renamed]
    assert renamed[0]["input"].endswith("a_renamed.ply")
    bad = rows[4:]
    assert all(r["status"] == "error" and "bad.ply" in r["error"] and r["flip_low"] is None for r in bad)
    good = rows[:4]
    assert all(r["status"] == "ok" and r["error"] == "" for r in good)
    for r in good:
        assert r["high_faces"] == 5120 and 0 < r["low_faces"] <= r["faces"]
        assert 0 < r["flip_mapped"] < r["flip_low"] < 1
        assert r["flip_ratio"] == pytest.approx(r["flip_mapped"] / r["flip_low"])
        assert r["hausdorff_max"] > 0 and r["frame_time_ratio"] > 0 and r["time_s"] > r["t_bake"] > 0
        assert r["worker"].startswith("tcp://")
        run_dir = tmp_path / r["run_dir"]
        assert json.loads((run_dir / "row.json").read_text())["key"] == r["key"]
        for name in ("comparison.png", "thumb.png", "metrics.json", "lod.obj", "report.html"):
            assert (run_dir / name).is_file(), name
    # the two runs that differ only in samples share one LOD (the same simplified mesh)
    assert a[0]["low_faces"] == a[1]["low_faces"] and a[0]["hausdorff_max"] == a[1]["hausdorff_max"]
    assert a[0]["t_simplify"] == a[1]["t_simplify"]
    assert not list((tmp_path / "runs").glob(".*"))  # no staging left behind

    summary = {"runs": 6, "ok": 4, "failed": 2, "ran": 4, "skipped": 0, "workers": 2, "wall_s": 1.0}
    write_results(rows, tmp_path, summary)
    table = pq.read_table(tmp_path / "results.parquet")
    assert table.num_rows == 6 and table.column_names == list(batch.COLUMN_NAMES)
    for column in ("input", "faces", "res", "samples", "flip_low", "flip_mapped", "flip_ratio", "hausdorff_max",
                   "frame_time_ratio", "time_s", "status", "error"):
        assert column in table.column_names
    assert str(table.schema.field("flip_mapped").type) == "double"
    assert table.column("status").to_pylist() == ["ok"] * 4 + ["error"] * 2
    page = (tmp_path / "report.html").read_text()
    assert page.count("thumb.png") == 4 and "plots/flip_vs_faces.png" in page
    assert (tmp_path / "plots" / "flip_vs_faces.png").stat().st_size > 1000


def test_a_worker_killed_in_the_middle_of_a_run_is_retried_elsewhere(client, meshes, tmp_path):
    runs = _runs(_spec(meshes, ["a.ply", "b.ply"], faces=(120,)))
    pids = client.run(os.getpid)
    result = {}
    thread = threading.Thread(target=lambda: result.update(
        outcome=batch.run_batch(client, runs, tmp_path, write=write_run)))
    thread.start()
    killed = None
    deadline = time.monotonic() + 120
    while killed is None and time.monotonic() < deadline:
        busy = {w: keys for w, keys in client.processing().items() if any(str(k).startswith("run-") for k in keys)}
        if busy:
            time.sleep(0.5)  # well inside the run (each takes seconds)
            killed = next(iter(busy))
            os.kill(pids[killed], signal.SIGKILL)
        time.sleep(0.05)
    thread.join(timeout=240)
    assert killed is not None and not thread.is_alive()
    rows = result["outcome"].rows
    assert len(rows) == 2 and all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    assert killed not in {r["worker"] for r in rows}
    assert all((tmp_path / r["run_dir"] / "row.json").is_file() for r in rows)


def test_the_command_runs_on_an_existing_scheduler(client, meshes, tmp_path):
    (tmp_path / "spec.toml").write_text(SPEC.format(inputs=f'"{meshes}/b.ply"', faces=[150], samples=[1]))
    client.wait_for_workers(2, timeout=120)  # (after the kill above, the restarted worker may still be starting)
    address = client.scheduler.address
    done = subprocess.run([sys.executable, "-m", "meshlab_vis.cli", "batch", str(tmp_path / "spec.toml"), "--out",
                           str(tmp_path / "out"), "--scheduler", address], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "1/1 runs ok" in done.stdout and "on 2 workers" in done.stderr
    assert json.loads((tmp_path / "out" / "batch.json").read_text())["workers"] == 2
    assert client.run(lambda: os.environ.get("NUMBA_NUM_THREADS")) == dict.fromkeys(client.run(os.getpid), "1")


def _children(pid: int) -> list:
    import psutil

    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def test_the_command_killed_mid_grid_resumes_only_what_is_missing(meshes, tmp_path):
    (tmp_path / "spec.toml").write_text(SPEC.format(inputs=f'"{meshes}/a.ply", "{meshes}/bad.ply"',
                                                    faces=[100, 150, 200, 300], samples=[1]))
    out = tmp_path / "out"
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW")}
    command = [sys.executable, "-m", "meshlab_vis.cli", "batch", str(tmp_path / "spec.toml"), "--out", str(out),
               "--workers", "2", "--quiet"]
    first = subprocess.Popen(command, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 180
    while len(list(out.glob("runs/*/row.json"))) < 1 and time.monotonic() < deadline and first.poll() is None:
        time.sleep(0.1)
    workers = _children(first.pid)
    first.send_signal(signal.SIGKILL)
    first.wait()
    for child in workers:  # the orphaned worker processes: gone, or finishing their run
        try:
            child.kill()
        except Exception:
            pass
    done = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("runs/*/row.json")}
    assert 1 <= len(done) < 4, first.stderr.read().decode()[-2000:]

    logs_before = set((out / "logs").glob("*.log"))
    second = subprocess.run(command + ["--resume"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert second.returncode == 3, second.stderr[-2000:]  # bad.ply's rows failed, the rest succeeded
    summary = json.loads((out / "batch.json").read_text())
    assert summary["runs"] == 8 and summary["failed"] == 4 and summary["ok"] == 4
    assert summary["skipped"] == len(done) and summary["ran"] == 8 - len(done)  # 4 of them the bad input's
    assert {k: (out / "runs" / k / "row.json").stat().st_mtime_ns for k in done} == done  # kept, not recomputed
    table = pq.read_table(out / "results.parquet")
    assert table.num_rows == 8 and sorted(set(table.column("status").to_pylist())) == ["error", "ok"]
    assert "error:" not in second.stderr and "Traceback" not in second.stderr
    # The resumed batch's workers said nothing and exited cleanly (no abort at exit).
    logs = set((out / "logs").glob("*.log")) - logs_before
    assert len(logs) == 2 and all(log.read_text() == "" for log in logs), [log.read_text() for log in logs]
