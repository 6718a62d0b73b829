"""The batch's spec, grid and keys, without a cluster: what a spec may say, how its
inputs expand, and that a run's key follows the input's content, not its name."""

from __future__ import annotations

import dataclasses
import os
import shutil
from pathlib import Path

import pytest

from meshlab_vis.errors import OptionError
from meshlab_vis.pipeline.batch import (COLUMN_NAMES, RunSpec, error_row, expand_inputs, parse_spec, plan_runs,
                                        read_spec, run_key)
from meshlab_vis.pipeline.options import Options
from meshlab_vis.report.batch import arrow_table, csv_text

SPEC = """
[batch]
inputs  = ["meshes/*.ply", "default"]
faces   = [250, 500, 1000]
res     = [512, 1024]
samples = [1, 4]
size    = 256
"""


@pytest.fixture()
def folder(tmp_path):
    (tmp_path / "meshes").mkdir()
    for name, text in (("a.ply", "one"), ("b.ply", "two")):
        (tmp_path / "meshes" / name).write_text(text)
    return tmp_path


def test_the_grid_is_every_combination_per_input_with_globs_and_the_default(folder):
    spec = parse_spec(SPEC, folder)
    files = expand_inputs(spec, default_path=lambda: Path("/cache/default.npz"))
    assert files == [str(folder / "meshes" / "a.ply"), str(folder / "meshes" / "b.ply"), "/cache/default.npz"]
    runs = plan_runs(spec, files[:2] + [str(folder / "missing.ply")])
    assert len(runs) == 3 * 3 * 2 * 2
    assert [(r.options.faces, r.options.res, r.options.samples) for r in runs[:3]] == [(250, 512, 1), (250, 512, 4),
                                                                                      (250, 1024, 1)]
    assert all(r.options.view_size == 256 for r in runs)
    missing = [r for r in runs if r.input.endswith("missing.ply")]
    assert all(r.digest is None and "cannot read" in r.problem for r in missing)
    assert len({r.key for r in runs if r.digest}) == 2 * 12


def test_the_same_content_under_another_name_is_the_same_run(folder):
    shutil.copy(folder / "meshes" / "a.ply", folder / "renamed.ply")
    spec = parse_spec('[batch]\ninputs = ["meshes/a.ply", "renamed.ply", "meshes/b.ply"]\nfaces = [300]', folder)
    a, renamed, b = plan_runs(spec, expand_inputs(spec, default_path=Path))
    assert a.key == renamed.key and a.input != renamed.input
    assert b.key != a.key
    assert run_key(a.digest, a.options) == a.key
    assert run_key(a.digest, dataclasses.replace(a.options, view_size=256)) != a.key
    assert a.key.startswith("f300_r")


@pytest.mark.parametrize("text, needle", [
    ("[batch]\nfaces = [300]", "needs inputs"),
    ('[batch]\ninputs = ["x"]\nfaces = []', "faces is empty"),
    ('[batch]\ninputs = ["x"]\nfaces = [300, "many"]', "whole numbers"),
    ('[batch]\ninputs = ["x"]\nres = [8]', "map size between"),
    ('[batch]\ninputs = ["x"]\nsamples = [3]', "square number"),
    ('[batch]\ninputs = ["x"]\nsize = 10', "view size"),
    ('[batch]\ninputs = ["x"]\ncolour = "red"', "unknown key"),
    ('[batch]\ninputs = ["x"]\nshadows = 1', "give a bool"),
    ('[grid]\ninputs = ["x"]', r"one \[batch\] table"),
    ("[batch\n", "not valid TOML"),
])
def test_a_bad_spec_is_refused_by_name(text, needle, tmp_path):
    with pytest.raises(OptionError, match=needle):
        parse_spec(text, tmp_path)


def test_a_glob_that_matches_nothing_or_a_missing_spec_is_an_error(tmp_path):
    spec = parse_spec('[batch]\ninputs = ["*.obj"]', tmp_path)
    with pytest.raises(OptionError, match="matches no file"):
        expand_inputs(spec, default_path=Path)
    with pytest.raises(OptionError, match="no such spec file"):
        read_spec(tmp_path / "nope.toml")


def test_error_rows_keep_their_column_types_in_parquet_and_csv():
    run = RunSpec(input="bad.ply", options=Options(faces=300), digest="ab" * 16)
    row = error_row(run, "bad.ply: cannot parse")
    table = arrow_table([row, {**row, "status": "ok", "error": "", "flip_low": 0.5, "high_faces": 10}])
    assert table.column_names == list(COLUMN_NAMES)
    assert str(table.schema.field("flip_low").type) == "double" and str(table.schema.field("faces").type) == "int64"
    assert table.column("flip_low").to_pylist() == [None, 0.5]
    lines = csv_text([row]).splitlines()
    assert lines[0].split(",") == list(COLUMN_NAMES) and "bad.ply: cannot parse" in lines[1]


def test_workers_get_a_headless_window_and_their_share_of_the_threads(monkeypatch):
    from meshlab_vis.pipeline.batch import headless_window, native_threads_for, worker_environment

    monkeypatch.setenv("VTK_DEFAULT_OPENGL_WINDOW", "vtkOSOpenGLRenderWindow")
    assert headless_window() == "vtkOSOpenGLRenderWindow"  # the user's choice is kept
    monkeypatch.delenv("VTK_DEFAULT_OPENGL_WINDOW")
    assert headless_window() in ("vtkEGLRenderWindow", "vtkOSOpenGLRenderWindow", None)
    env = worker_environment(1)
    threads = ("NUMBA_NUM_THREADS", "LP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "IGL_NUM_THREADS")
    assert {env[name] for name in threads} == {"1"}
    assert native_threads_for(1) == (os.cpu_count() or 1) and native_threads_for(10_000) == 1


def test_the_command_refuses_a_bad_spec_before_starting_workers(tmp_path, capsys):
    from meshlab_vis.cli import main

    assert main(["batch", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "out")]) == 2
    assert "error:" in capsys.readouterr().err and not (tmp_path / "out").exists()
    (tmp_path / "spec.toml").write_text('[batch]\ninputs = ["*.ply"]\n')
    assert main(["batch", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "out")]) == 2
    assert "matches no file" in capsys.readouterr().err and not (tmp_path / "out").exists()
