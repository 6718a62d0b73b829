"""``meshlab-vis view``: the scripted screenshot of the real window, and the error without
a display."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from data_gen import bunny_path

pytestmark = pytest.mark.qt


def test_screenshot_command_writes_the_window(tmp_path):
    import imageio.v3 as iio

    out = tmp_path / "shot.png"
    cmd = [sys.executable, "-m", "meshlab_vis.cli", "view", str(bunny_path()), "--screenshot", str(out),
           "--faces", "200", "--res", "64", "--technique", "normal_map", "--shadows", "pcf", "--size", "1200x520"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-3000:]
    img = iio.imread(out)[..., :3].astype(np.int16)
    assert img.shape[0] >= 480 and img.shape[1] >= 1100
    # The three views share the right part of the window: each third must show the model.
    h, w, _ = img.shape
    views = img[int(0.2 * h):int(0.9 * h), int(0.3 * w):]
    for third in np.array_split(views, 3, axis=1):
        assert third.std() > 5 and (third < 200).any(axis=2).mean() > 0.02


def test_missing_display_is_an_error_with_advice(monkeypatch):
    from meshlab_vis.cli import main

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", "--screenshot", "x.png"]) == 2


def _cli(args, env, code=None):
    cmd = [sys.executable, "-c", code, *args] if code else [sys.executable, "-m", "meshlab_vis.cli", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)


def test_without_a_display_one_line_says_how_to_run_it_under_xvfb():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM")}
    for args in (["view"], ["view", str(bunny_path()), "--screenshot", "x.png"]):
        proc = _cli(args, env)
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1, proc.stderr
        assert lines[0].startswith("error: ") and "display" in lines[0]
        assert "xvfb-run -a .venv/bin/meshlab-vis view" in lines[0]
        assert "internal error" not in proc.stderr and proc.stdout == ""
    assert not os.path.exists("x.png")


def test_without_the_viewer_s_packages_one_line_names_the_install_step():
    # PySide6 made unimportable (as in an install without the viewer's extra).
    code = ("import sys; sys.modules['PySide6'] = None; from meshlab_vis.cli import main; "
            "sys.exit(main(sys.argv[1:]))")
    proc = _cli(["view"], dict(os.environ, DISPLAY=os.environ.get("DISPLAY", ":0")), code)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "make demo" in lines[0] and "internal error" not in lines[0]
