"""The viewer's controller without any window: loading, pipeline runs through the stage
cache, one job at a time, cancelling, errors, export, the report, the disk cache, the
light."""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

from data_gen import bunny_path, flat_plane
from meshlab_vis.io.npz import save_npz
from meshlab_vis.pipeline.options import Options
from meshlab_vis.pipeline.stages import LOD_STAGES

pytestmark = pytest.mark.qt


def _open(wait_for, c, path):
    wait_for(c.loaded, lambda: c.open_path(path), 60_000)


def _run(wait_for, c, options):
    wait_for(c.lod_ready, lambda: c.run_pipeline(options))


def test_load_gives_the_model_its_key_bounds_and_ground(wait_for, controller, tmp_path):
    c = controller
    path = tmp_path / "bunny.obj"
    shutil.copy(bunny_path(), path)
    _open(wait_for, c, path)
    st = os.stat(path)
    assert c.high.n_faces == 56172 and c.high.N.shape == c.high.V.shape
    assert c.high_path == path.resolve() and c.high_key == (str(path.resolve()), st.st_mtime_ns, st.st_size)
    assert np.array_equal(c.high_bounds, [c.high.V.min(axis=0), c.high.V.max(axis=0)])
    assert c.diagonal() == pytest.approx(np.linalg.norm(np.ptp(c.high.V, axis=0)))
    assert c.high_actor.GetMapper().GetInput().GetNumberOfCells() == 56172
    # The ground: two triangles just below the model, wider than it.
    lo, hi = c.high_bounds
    assert c.ground.n_faces == 2 and np.allclose(c.ground.V[:, 1], c.ground.V[0, 1])
    assert lo[1] - 0.01 * c.diagonal() < c.ground.V[0, 1] < lo[1]
    assert np.ptp(c.ground.V[:, 0]) > hi[0] - lo[0] and np.ptp(c.ground.V[:, 2]) > hi[2] - lo[2]
    assert c.lod is None and c.job is None and c.errors == []
    # Another version of the file is another key (the caches must not mix them up).
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
    before = c.high_key
    _open(wait_for, c, path)
    assert c.high_key != before and c.high_key[2] == before[2]


def test_the_built_in_model_comes_from_the_source_it_is_given(wait_for, make_controller, tmp_path):
    """The viewer imports no command: ``meshlab-vis view`` hands it the command line's
    inputs; without them there is no built-in model, only files."""
    plane = flat_plane(n=4)
    built_in = tmp_path / "built-in.npz"
    save_npz(plane, built_in)

    class Source:
        def load(self, path, progress):
            return (plane, built_in) if path is None else (None, path)

        def default_path(self):
            return built_in

    c = make_controller(source=Source())
    _open(wait_for, c, None)
    assert c.high.n_faces == plane.n_faces and c.high_path == built_in
    plain = make_controller()
    message = wait_for(plain.job_failed, lambda: plain.open_path(None))[0]
    assert "no built-in model" in message and plain.high is None


def test_pipeline_reruns_only_the_stages_downstream(qtbot, wait_for, controller, small_options):
    c = controller
    _open(wait_for, c, bunny_path())
    planned = []
    c.planned.connect(planned.append)
    runs = [
        (small_options, list(LOD_STAGES)),
        (Options(faces=200, res=64, samples=4), ["bake"]),
        (Options(faces=200, res=128, samples=4), ["atlas", "tangents", "bake"]),
        (small_options, []),
    ]
    for options, stages in runs:
        assert c.plan(options) == stages
        _run(wait_for, c, options)
        assert c.cache.ran == stages and planned[-1] == stages
        assert c.lod.low.n_faces <= options.faces and c.lod.bake.normal_ts.shape[:2] == (options.res, options.res)
    assert c.run_summary() == "nothing (cached)"
    assert c.errors == []


def test_one_job_at_a_time_and_every_job_ends(qtbot, wait_for, controller, small_options):
    c = controller
    started, ended, notices = [], [], []
    c.job_started.connect(started.append)
    c.job_ended.connect(lambda: ended.append(True))
    c.status.connect(lambda message, ms: notices.append(message))
    with qtbot.waitSignal(c.loaded, timeout=60_000):
        assert c.open_path(bunny_path())
        assert not c.open_path(bunny_path())
        assert notices[-1] == "busy: load is running (cancel it first)"
    assert c.job is None and started == ["load"] and ended == [True]
    with qtbot.waitSignal(c.lod_ready, timeout=120_000):
        assert c.run_pipeline(small_options)
        assert not c.run_pipeline(small_options) and not c.open_path(bunny_path())
        assert notices[-1] == "busy: pipeline is running (cancel it first)"
    assert c.job is None and started == ["load", "pipeline"] and len(ended) == 2 and c.errors == []


def test_cancel_stops_a_run_and_keeps_the_cached_stages(qtbot, wait_for, controller):
    c = controller
    _open(wait_for, c, bunny_path())
    big = Options(faces=300, res=1024, samples=16)

    def cancel_in_bake(stage, fraction, message):
        if stage == "bake" and c.job is not None:
            c.cancel_job()

    c.job_progressed.connect(cancel_in_bake)
    with qtbot.waitSignal(c.job_cancelled, timeout=120_000):
        assert c.run_pipeline(big)
    c.job_progressed.disconnect(cancel_in_bake)
    qtbot.waitUntil(lambda: c.job is None, timeout=30_000)
    assert c.lod is None and c.errors == []
    # Everything before the bake was kept: only the bake is left to run.
    assert c.plan(big) == ["bake"]


def test_errors_are_recorded_and_announced(wait_for, controller, small_options, tmp_path):
    c = controller
    raised = []
    c.error_raised.connect(raised.append)
    assert not c.run_pipeline(small_options)
    assert not c.save_report(tmp_path / "report", small_options)
    assert c.export(tmp_path / "lod.obj") == []
    assert ["open a mesh first" in raised[0], "run the pipeline first" in raised[1],
            "nothing to export yet" in raised[2]] == [True, True, True]
    assert not (tmp_path / "report").exists() and not (tmp_path / "lod.obj").exists()
    bad = tmp_path / "broken.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    (message,) = wait_for(c.job_failed, lambda: c.open_path(bad), 30_000)
    assert raised[-1] == message and c.errors == raised and c.high is None and c.job is None


def test_export_writes_the_lod_as_obj_and_glb(wait_for, controller, small_options, tmp_path):
    import struct

    c = controller
    model = tmp_path / "model.obj"
    shutil.copy(bunny_path(), model)
    _open(wait_for, c, model)
    _run(wait_for, c, small_options)
    written = c.export(tmp_path / "lod.obj")
    assert [p.suffix for p in written][:2] == [".obj", ".mtl"] and all(p.is_file() for p in written)
    lines = written[0].read_text().splitlines()
    assert sum(line.startswith("f ") for line in lines) == c.lod.low.n_faces
    assert sum(line.startswith("v ") for line in lines) == len(c.lod.low.V)
    (glb,) = c.export(tmp_path / "lod.glb")
    data = glb.read_bytes()
    magic, version, length = struct.unpack("<4sII", data[:12])
    assert (magic, version, length) == (b"glTF", 2, len(data))
    # Never over the input file.
    size = model.stat().st_size
    assert c.export(model) == [] and "that is the input file" in c.errors[-1]
    assert model.stat().st_size == size


def test_save_report_writes_what_the_demo_writes(wait_for, controller, small_options, tmp_path):
    from meshlab_vis.report.demo import DEMO_FILES

    c = controller
    _open(wait_for, c, bunny_path())
    _run(wait_for, c, small_options)
    out = tmp_path / "report"
    (directory,) = wait_for(c.report_saved, lambda: c.save_report(out, small_options))
    assert directory == out
    for name in DEMO_FILES:
        assert (out / name).is_file(), name
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("flip", "ssim"):
        assert set(metrics[key]) == {"low", "mapped"} and all(0.0 <= v <= 1.0 for v in metrics[key].values())
    assert metrics["low_faces"] == c.lod.low.n_faces and metrics["high_faces"] == 56172
    assert metrics["input"] == str(c.high_path)
    assert {k: metrics["options"][k] for k in ("faces", "res", "samples")} == {"faces": 200, "res": 64, "samples": 1}
    assert metrics["options"]["up"] == c.up.axis == "y"  # the report's views stand on the model's up axis
    assert "render high" in metrics["timings_s"] and "compare" in metrics["timings_s"]
    assert c.errors == []


def test_a_restart_reads_every_stage_from_the_disk_cache(wait_for, make_controller, small_options, tmp_path):
    from meshlab_vis.pipeline.disk_cache import DiskCache

    first = make_controller(DiskCache(tmp_path / "cache"))
    _open(wait_for, first, bunny_path())
    assert not first.run_pipeline_if_cached(small_options)  # nothing on disk yet
    _run(wait_for, first, small_options)
    assert first.cache.loaded == []

    again = make_controller(DiskCache(tmp_path / "cache"))
    _open(wait_for, again, bunny_path())
    assert not again.high.V.flags.writeable  # memory-mapped from the disk cache
    assert not again.run_pipeline_if_cached(Options(faces=200, res=64, samples=4))  # the bake is not on disk
    wait_for(again.lod_ready, lambda: again.run_pipeline_if_cached(small_options))
    assert again.cache.ran == [] and again.cache.loaded == list(LOD_STAGES)
    assert again.run_summary() == "nothing (cached); read from disk: " + ", ".join(LOD_STAGES)
    assert np.array_equal(again.lod.low.F, first.lod.low.F)
    assert np.array_equal(again.lod.bake.normal_ts, first.lod.bake.normal_ts)
    memory_only = make_controller()
    _open(wait_for, memory_only, bunny_path())
    assert not memory_only.run_pipeline_if_cached(small_options)  # no disk cache: never at once


def test_lighting_places_the_key_light_at_the_panel_angles(wait_for, controller):
    c = controller
    _open(wait_for, c, bunny_path())
    center = c.high_bounds.mean(axis=0)
    for azimuth, elevation in ((-40.0, 50.0), (90.0, 5.0), (180.0, 89.0)):
        camera, light = c.lighting(azimuth, elevation, 0.25)
        d = np.subtract(light.position, center)
        # framing: the light 4 bounding radii (2 diagonals) away, at the elevation given
        # and the azimuth given relative to the camera's 30 degrees.
        assert np.linalg.norm(d) == pytest.approx(2 * c.diagonal())
        assert np.degrees(np.arcsin(d[1] / np.linalg.norm(d))) == pytest.approx(elevation)
        assert np.degrees(np.arctan2(d[0], d[2])) % 360 == pytest.approx((30.0 + azimuth) % 360)
        assert np.allclose(light.focal_point, center) and np.allclose(camera.focal_point, center)
        assert light.radius == 0.25 and light.kind == "spot"
