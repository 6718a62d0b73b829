"""Viewer frame times and startup, printed (run under a display, e.g. xvfb-run).

* startup: process start to the first frame of the full-resolution view, with the default
  model already cached (goal < 5 s);
* redraw: median frame time of each view at 800 x 600 while the camera orbits, for each
  shadow technique, on the default model's LOD (goal: LOD views >= 10 frames per second).

    xvfb-run -a -s "-screen 0 2800x1000x24" python benchmarks/bench_viewer.py [--res 1024]
"""

from __future__ import annotations

import time

T0 = time.perf_counter()

import argparse  # noqa: E402
import sys  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--res", type=int, default=1024, help="map resolution of the LOD (default 1024)")
    p.add_argument("--frames", type=int, default=10, help="timed frames per view and technique")
    p.add_argument("--shadows", nargs="*", default=["none", "shadow_map", "pcf", "pcss", "shadow_volume"])
    args = p.parse_args()

    from PySide6.QtCore import QSettings, QTimer
    from PySide6.QtWidgets import QApplication

    from meshlab_vis.defaults import VIEWER
    from meshlab_vis.viewer.command import check_display
    from meshlab_vis.viewer.stages import LodOptions
    from meshlab_vis.viewer.window import MainWindow
    import tempfile
    import numpy as np

    check_display()
    app = QApplication.instance() or QApplication(sys.argv[:1])
    scratch = tempfile.TemporaryDirectory()
    win = MainWindow(settings=QSettings(f"{scratch.name}/v.ini", QSettings.IniFormat), quiet_errors=True)
    win.show()
    marks = {}

    def loaded():
        marks["first_frame"] = time.perf_counter() - T0
        app.quit()

    win.loaded.connect(loaded)
    win.job_failed.connect(lambda m: (print("error:", m), app.quit()))
    QTimer.singleShot(0, lambda: win.open_path(None))
    app.exec()
    if "first_frame" not in marks:
        return 1
    high_view = win.row.views["high"]
    print(f"startup to first frame (cached default model, {win.high.n_faces:,} triangles): "
          f"{marks['first_frame']:.2f} s  (goal < 5 s: {'met' if marks['first_frame'] < 5 else 'NOT met'})")
    print(f"  of which the first full-resolution frame: {high_view.frame_times[0]:.2f} s")

    win.pipeline.set_options(LodOptions(faces=VIEWER.faces, res=args.res, samples=1))
    t = time.perf_counter()
    win.lod_ready.connect(app.quit)
    win.run_pipeline()
    app.exec()
    if win.lod is None:
        return 1
    print(f"pipeline on the default model: {time.perf_counter() - t:.1f} s, LOD {win.lod.low.n_faces} triangles")

    # Each view at 800 x 600: the row needs 3 x 800 pixels plus the side panel.
    win.resize(370 + 3 * (VIEWER.view_width + 16), VIEWER.view_height + 140)
    app.processEvents()
    win.shading.select("normal_map")
    print(f"{'shadows':<15s} " + " ".join(f"{k:>22s}" for k in win.row.views))
    for mode in args.shadows:
        win.shadows.select(mode)
        app.processEvents()
        row = []
        for key, view in win.row.views.items():
            cam = view.renderer.GetActiveCamera()
            times = []
            frames = args.frames if key != "high" else 2
            for i in range(frames):
                cam.Azimuth(3.0)
                view.renderer.ResetCameraClippingRange()
                t0 = time.perf_counter()
                view.window.Render()
                view.window.WaitForCompletion()
                times.append(time.perf_counter() - t0)
            w, h = view.window.GetSize()
            ms = float(np.median(times)) * 1000
            row.append(f"{ms:7.1f} ms {1000 / ms:5.1f} fps {w}x{h}")
        print(f"{mode:<15s} " + " ".join(f"{r:>22s}" for r in row))
    print("goal: LOD views (low, mapped) >= 10 fps at 800x600")
    win.close()
    scratch.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
