"""Viewer frame times and startup, printed (run under a display, e.g. xvfb-run).

* startup: process start to the first frame of the window, and to the first frame of the
  full-resolution view, with the default model already cached (goal < 5 s);
* redraw: median frame time of each view at exactly 800 x 600 pixels (checked, and
  printed, from each render window's size) while the camera orbits, for each shadow
  technique, on the default model's LOD (goal: LOD views >= 10 frames per second).
  ``own`` is one view's frame; ``drag`` is what a drag in that LOD view costs, its frame
  plus the linked redraw of the other LOD view (the full-resolution view redraws later,
  once the camera rests).

    xvfb-run -a -s "-screen 0 3000x1000x24" python benchmarks/bench_viewer.py [--res 1024]
"""

from __future__ import annotations

import time

T0 = time.perf_counter()

import argparse  # noqa: E402
import sys  # noqa: E402


def wait_for(signal, timeout_s: float) -> bool:
    """Run a local event loop until ``signal`` fires; False on timeout.

    A local loop, not ``QApplication.exec``/``quit``: after ``quit`` the window no longer
    applies resizes (its resize events stay pending), so the views would keep their size.
    """
    from PySide6.QtCore import QEventLoop, QTimer

    loop = QEventLoop()
    fired = []
    signal.connect(lambda *_: (fired.append(True), loop.quit()))
    QTimer.singleShot(int(timeout_s * 1000), loop.quit)
    loop.exec()
    return bool(fired)


def settle(app, condition, timeout_s: float) -> bool:
    """Process events until ``condition()`` holds (window-system round trips are async)."""
    end = time.perf_counter() + timeout_s
    while time.perf_counter() < end:
        app.processEvents()
        if condition():
            return True
        time.sleep(0.02)
    return condition()


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--res", type=int, default=1024, help="map resolution of the LOD (default 1024)")
    p.add_argument("--frames", type=int, default=10, help="timed frames per view and technique")
    p.add_argument("--shadows", nargs="*", default=["none", "shadow_map", "pcf", "pcss", "shadow_volume"])
    args = p.parse_args()

    import tempfile

    import numpy as np
    from PySide6.QtCore import QSettings
    from PySide6.QtWidgets import QApplication

    from meshlab_vis.defaults import VIEWER
    from meshlab_vis.viewer.command import check_display
    from meshlab_vis.viewer.stages import LodOptions
    from meshlab_vis.viewer.window import MainWindow

    check_display()
    app = QApplication.instance() or QApplication(sys.argv[:1])
    scratch = tempfile.TemporaryDirectory()
    # As ``meshlab-vis view`` starts: the model loads while the window is being built.
    win = MainWindow(settings=QSettings(f"{scratch.name}/v.ini", QSettings.IniFormat), quiet_errors=True,
                     preload=True)
    marks = {}
    win.first_frame.connect(lambda: marks.setdefault("window", time.perf_counter() - T0))
    win.show()
    win.loaded.connect(lambda: marks.setdefault("high", time.perf_counter() - T0))
    win.job_failed.connect(lambda m: print("error:", m))
    if not wait_for(win.loaded, 300):
        return 1
    high_view = win.row.views["high"]
    w, h = high_view.window.GetSize()
    print(f"startup (cached default model, {win.high.n_faces:,} triangles, window "
          f"{win.width()}x{win.height()}, views {w}x{h}):")
    print(f"  to the window's first frame: {marks['window']:.2f} s")
    print(f"  to the full-resolution view's first frame: {marks['high']:.2f} s "
          f"(goal < 5 s: {'met' if marks['high'] < 5 else 'NOT met'}), that frame {high_view.frame_times[-1]:.2f} s")

    win.pipeline.set_options(LodOptions(faces=VIEWER.faces, res=args.res, samples=1))
    t = time.perf_counter()
    win.run_pipeline()
    if not wait_for(win.lod_ready, 600) or win.lod is None:
        return 1
    print(f"pipeline on the default model: {time.perf_counter() - t:.1f} s, LOD {win.lod.low.n_faces} triangles")

    # Each view exactly 800 x 600: fix the render widgets' size and let the window fit them.
    size = (VIEWER.view_width, VIEWER.view_height)
    for view in win.row.views.values():
        view.plotter.setFixedSize(*size)
    # minimumSizeHint, not adjustSize: adjustSize caps a window at 2/3 of the screen.
    win.resize(win.minimumSizeHint())
    if not settle(app, lambda: all(v.window.GetSize() == size for v in win.row.views.values()), 60):
        got = {k: v.window.GetSize() for k, v in win.row.views.items()}
        screen = app.primaryScreen().size()
        print(f"error: the views did not reach {size[0]}x{size[1]} (got {got}; window {win.width()}x{win.height()}, "
              f"screen {screen.width()}x{screen.height()}: use a wider virtual screen)")
        return 1
    print(f"window {win.width()}x{win.height()}; view sizes: "
          + ", ".join(f"{k} {v.window.GetSize()[0]}x{v.window.GetSize()[1]}" for k, v in win.row.views.items()))

    win.shading.select("normal_map")
    print(f"{'shadows':<14s} {'high own':>18s} {'low own':>18s} {'mapped own':>18s} {'drag in low':>18s}"
          f" {'drag in mapped':>18s}  bakes")
    for mode in args.shadows:
        win.shadows.select(mode)
        app.processEvents()
        own, drag = {}, {}
        bakes0 = {k: getattr(v.live.technique, "bakes", 0) for k, v in win.row.views.items()}
        for key, view in win.row.views.items():
            cam = view.renderer.GetActiveCamera()
            totals = []
            frames = args.frames if key != "high" else 2
            for _ in range(frames):
                cam.Azimuth(3.0)
                view.renderer.ResetCameraClippingRange()
                t0 = time.perf_counter()
                view.window.Render()  # the other LOD view redraws from this frame's end
                totals.append(time.perf_counter() - t0)
            # Only this loop draws this view (the linked redraws go to the others).
            own[key] = float(np.median(view.frame_times[-frames:]))
            drag[key] = float(np.median(totals))
            # The full-resolution view was only queued: let it redraw before the next view.
            win.row.flush_pending()
        bakes = {k: getattr(v.live.technique, "bakes", 0) - bakes0[k] for k, v in win.row.views.items()}

        def cell(s):
            return f"{s * 1000:7.1f} ms {1 / s:5.1f} fps"

        print(f"{mode:<14s} {cell(own['high']):>18s} {cell(own['low']):>18s} {cell(own['mapped']):>18s} "
              f"{cell(drag['low']):>18s} {cell(drag['mapped']):>18s}  {bakes}")
    print(f"goal: LOD views (low, mapped) >= 10 fps at {size[0]}x{size[1]}; bakes: shadow-map renders "
          "while only the camera moved (the first frame after a switch bakes once)")
    win.close()
    scratch.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
