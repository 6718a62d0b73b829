"""``meshlab-vis view [PATH]``: the desktop viewer, and its scripted screenshot mode.

The window opens on the model (PATH, or the built-in one) and makes its LOD at once with
the demo's options (``defaults.VIEWER``), reading every stage the disk cache holds.
``--screenshot OUT.png`` opens the real window, loads the model, runs the pipeline,
applies ``--technique`` and ``--shadows``, renders, grabs the whole window to OUT.png and
exits 0 (1 if any step failed). Without a display (or without the viewer's packages) the
command says so in one line and exits 2. Qt is imported inside :func:`run`, after those
checks, so that the rest of the command line starts without it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from meshlab_vis.commands.arguments import add_up_argument
from meshlab_vis.commands.inputs import MESH_HELP, Inputs, add_input_options
from meshlab_vis.defaults import VIEWER
from meshlab_vis.errors import MeshlabVisError, OptionError
from meshlab_vis.pipeline.disk_cache import DiskCache, default_directory
from meshlab_vis.viewer.techniques import MATERIALS, SHADOW_TECHNIQUES

#: How to run the viewer on a machine without a display.
XVFB_HINT = "run it under Xvfb: xvfb-run -a .venv/bin/meshlab-vis view"


def _choices():
    return tuple(MATERIALS), tuple(SHADOW_TECHNIQUES)


def add_arguments(parser) -> None:
    materials, shadows = _choices()
    parser.add_argument("path", nargs="?", type=Path, help=f"{MESH_HELP} (default: the built-in model)")
    add_input_options(parser)
    parser.add_argument("--screenshot", type=Path, metavar="OUT.png",
                        help="run the pipeline, save the window to OUT.png and exit")
    parser.add_argument("--technique", choices=materials, help="shading technique of the LOD + maps view")
    parser.add_argument("--shadows", choices=shadows, help="shadow technique")
    parser.add_argument("--faces", type=int, help=f"LOD face count (default {VIEWER.faces})")
    parser.add_argument("--res", type=int, help=f"map resolution (default {VIEWER.res})")
    parser.add_argument("--samples", type=int, help=f"bake samples per texel (default {VIEWER.samples})")
    parser.add_argument("--size", type=str, default=None, metavar="WxH",
                        help="window size in pixels, e.g. 1600x700 (default: as last time)")
    add_up_argument(parser)


class MissingDisplay(MeshlabVisError):
    """The viewer was started without a display, or without its packages."""


def check_display() -> None:
    """Raise :class:`MissingDisplay` when Qt would have no OpenGL-capable display."""
    platform = os.environ.get("QT_QPA_PLATFORM", "")
    if platform.startswith("offscreen") or platform.startswith("minimal"):
        raise MissingDisplay(f"QT_QPA_PLATFORM={platform} gives Qt no OpenGL context: unset it, or {XVFB_HINT}")
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise MissingDisplay(f"the viewer needs a display and none is set (DISPLAY, WAYLAND_DISPLAY); {XVFB_HINT}")


def _window_class():
    """:class:`~meshlab_vis.viewer.window.MainWindow`, or :class:`MissingDisplay` naming
    the install step when the viewer's packages (PySide6) are missing."""
    try:
        from meshlab_vis.viewer.window import MainWindow
    except ImportError as exc:
        raise MissingDisplay(f"the viewer's packages are not installed ({exc}): run `make demo`, or "
                             "pip install 'meshlab_vis[viewer]'") from None
    return MainWindow


def _size(text: str | None) -> tuple[int, int] | None:
    if not text:
        return None
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise OptionError(f"--size {text!r}: use WIDTHxHEIGHT, e.g. 1600x700") from None
    if not (320 <= w <= 8192 and 240 <= h <= 8192):
        raise OptionError(f"--size {text}: use 320x240 to 8192x8192")
    return w, h


def make_window(args, *, settings=None, quiet_errors: bool = False, disk_cache=None):
    """A shown :class:`~meshlab_vis.viewer.window.MainWindow` with the options of ``args``,
    already loading ``args.path``."""
    win = _window_class()(settings=settings, quiet_errors=quiet_errors, preload=True, path=args.path,
                          disk_cache=disk_cache, source=Inputs(getattr(args, "weld", None)), up=args.up)
    o = win.pipeline.options()
    win.pipeline.set_options(type(o)(faces=args.faces or o.faces, method=o.method, res=args.res or o.res,
                                     samples=args.samples or o.samples, gutter=o.gutter))
    if args.technique:
        win.choose_technique(args.technique)
    if args.shadows:
        win.shadows.select(args.shadows)
    size = _size(args.size)
    if size:
        win.resize(*size)
    win.show()
    return win


def run(args) -> int:
    check_display()
    _size(args.size)  # reject a bad size before any window opens
    _window_class()
    from PySide6.QtCore import QSettings, QTimer
    from PySide6.QtWidgets import QApplication

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("meshlab-vis")
    scripted = args.screenshot is not None
    settings = disk_cache = None
    if scripted:
        # A scripted figure must not depend on (or change) the user's saved settings or
        # cached results.
        import tempfile

        scratch = tempfile.TemporaryDirectory(prefix="meshlab-vis-view-")
        settings = QSettings(str(Path(scratch.name) / "viewer.ini"), QSettings.IniFormat)
    else:
        disk_cache = DiskCache(default_directory())
    win = make_window(args, settings=settings, quiet_errors=scripted, disk_cache=disk_cache)
    status = {"code": 0}
    if scripted:
        def fail(message):
            print(f"error: {message}", file=sys.stderr)
            status["code"] = 1
            app.quit()

        def shoot():
            win.save_screenshot(Path(args.screenshot))
            status["code"] = 1 if win.controller.errors else 0
            for e in win.controller.errors:
                print(f"error: {e}", file=sys.stderr)
            app.quit()

        # The window runs the pipeline as the model opens.
        win.lod_ready.connect(lambda: QTimer.singleShot(50, shoot))
        win.controller.job_failed.connect(fail)
        win.controller.job_cancelled.connect(lambda: fail("cancelled"))
    app.exec()
    if scripted:
        win.close()
        scratch.cleanup()
    return status["code"]
