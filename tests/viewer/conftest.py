"""Shared fixtures of the viewer tests: a display check, windows, controllers, and
waiting for a job's signal.

These tests need a display. Without one they fail (never skip): run them with
``make test`` or ``xvfb-run -a -s "-screen 0 1920x1080x24" python -m pytest tests/viewer``.
"""

from __future__ import annotations

import os

import pytest

#: Pipeline options small enough for a run on the bunny in seconds.
SMALL = dict(faces=200, res=64, samples=1)


@pytest.fixture(scope="session", autouse=True)
def needs_display():
    # Session scope: it must run before pytest-qt's session-wide QApplication, which
    # aborts the whole process when there is no display.
    if not os.environ.get("DISPLAY"):
        pytest.fail("the viewer tests need an X display and DISPLAY is not set: run them under Xvfb, "
                    "e.g. `make test` or `xvfb-run -a -s \"-screen 0 1920x1080x24\" "
                    ".venv/bin/python -m pytest tests/viewer`")
    if os.environ.get("QT_QPA_PLATFORM", "").startswith("offscreen"):
        pytest.fail("QT_QPA_PLATFORM=offscreen gives Qt no OpenGL context: unset it and use Xvfb")


@pytest.fixture
def small_options():
    """The pipeline options of a quick run (``SMALL``)."""
    from meshlab_vis.pipeline.options import Options

    return Options(**SMALL)


@pytest.fixture
def wait_for(qtbot):
    """``wait_for(signal, start, timeout_ms)``: call ``start()`` (which must return True:
    the job started) and wait for ``signal``; returns the signal's arguments."""

    def wait(signal, start, timeout=120_000):
        with qtbot.waitSignal(signal, timeout=timeout) as blocker:
            assert start()
        return blocker.args

    return wait


@pytest.fixture
def make_controller(qtbot):
    """``make_controller(disk_cache=None, source=None)``: a controller (no window), shut
    down and deleted at the end of the test."""
    import shiboken6

    from meshlab_vis.viewer.controller import ViewerController

    made = []

    def make(disk_cache=None, source=None):
        made.append(ViewerController(disk_cache, source=source))
        return made[-1]

    yield make
    for controller in made:
        controller.shutdown()
        # Deleted now, on the thread that owns it, not whenever the garbage collector
        # gets to it.
        shiboken6.delete(controller)


@pytest.fixture
def controller(make_controller):
    return make_controller()


@pytest.fixture
def make_window(qtbot, tmp_path, small_options):
    """``make_window(disk_cache=None)``: a shown window with its settings in
    ``tmp_path`` and the small pipeline options."""
    from PySide6.QtCore import QSettings

    from meshlab_vis.commands.inputs import INPUTS
    from meshlab_vis.viewer.window import MainWindow

    def make(disk_cache=None):
        win = MainWindow(settings=QSettings(str(tmp_path / "viewer.ini"), QSettings.IniFormat), quiet_errors=True,
                         disk_cache=disk_cache, source=INPUTS)
        win.resize(1200, 520)
        win.pipeline.set_options(small_options)
        qtbot.addWidget(win)
        win.show()
        qtbot.waitExposed(win)
        return win

    return make


@pytest.fixture
def window(make_window):
    win = make_window()
    yield win
    win.close()
