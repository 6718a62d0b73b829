"""Viewer frame rates during a drag, and startup, printed (run under a display, e.g. xvfb-run).

* drag: mouse events (press, moves, release) sent to each LOD view's render widget, as a
  user's drag delivers them, with every view exactly 800 x 600 pixels (checked, and
  printed, from each render window's size), for every shadow technique, on the default
  model's LOD. A drag rotates the shared camera, so each event redraws both LOD views
  (the full-resolution view redraws once the camera rests). Per event: the time from the
  event to both LOD views' new frames being on screen (each view's frame ends with its
  buffer swap), i.e. the frame rate a user sees. Goal: >= 10 frames per second. ``own``
  is one view's median frame time; the full-resolution view's frame time is printed as
  its redraw after the drag took. The modes are measured in ``--rounds`` rounds; each
  figure is the median over the rounds (the machine may be busy with other work).
* startup: process start to the first frame of the window with every view drawn (the
  original, the LOD and the LOD with maps), the default model and the pipeline's results
  cached on disk, started as ``meshlab-vis view`` starts (goal < 5 s); also to the model's
  first frame with nothing but the model file (a first start).

    xvfb-run -a -s "-screen 0 3000x1000x24" python benchmarks/bench_viewer.py [--res 1024]
"""

from __future__ import annotations

import time

T0 = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402

MODES = ("none", "shadow_map", "pcf:3x3", "pcf:5x5", "pcf:poisson", "pcss", "area_light", "shadow_volume")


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
        time.sleep(0.005)
    return condition()


def select_mode(win, spec: str) -> None:
    """Select a shadow technique, ``key`` or ``key:kernel``."""
    key, _, kernel = spec.partition(":")
    win.shadows.select(key)
    if kernel:
        _, combo = win.shadows.forms[key].widgets["kernel"]
        combo.setCurrentIndex(combo.findData(kernel))


def drag(app, win, key: str, events: int) -> tuple[list[float], list[float]]:
    """Seconds from each mouse-move event of a left-button drag in view ``key`` to both
    LOD views' frames for it, and the CPU seconds (all the process's threads) the
    process spent on it."""
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

    canvas = win.row.views[key].canvas
    lod_views = [win.row.views[k] for k in ("low", "mapped")]

    def send(kind, x, y, button, buttons):
        p = QPointF(x, y)
        QApplication.sendEvent(canvas, QMouseEvent(kind, p, canvas.mapToGlobal(p), button, buttons, Qt.NoModifier))

    x, y = canvas.width() // 2, canvas.height() // 2
    send(QEvent.MouseButtonPress, x, y, Qt.LeftButton, Qt.LeftButton)
    app.processEvents()
    times, cpu = [], []
    for _ in range(events):
        before = [v.frames for v in lod_views]
        t0, c0 = time.perf_counter(), time.process_time()
        x += 6
        send(QEvent.MouseMove, x, y, Qt.NoButton, Qt.LeftButton)
        if not settle(app, lambda: all(v.frames > n for v, n in zip(lod_views, before)), 60):
            raise RuntimeError(f"a drag event in the {key} view did not redraw both LOD views")
        app.processEvents()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    send(QEvent.MouseButtonRelease, x, y, Qt.LeftButton, Qt.NoButton)
    app.processEvents()
    return times, cpu


def measure_mode(app, win, spec: str, events: int) -> dict | None:
    """One drag in each LOD view with one shadow technique: median seconds per event,
    median own frame of each LOD view, the original's frame after the drags, bakes."""
    import numpy as np

    select_mode(win, spec)
    app.processEvents()
    win.row.flush_pending()
    bakes0 = {k: getattr(v.live.technique, "bakes", 0) for k, v in win.row.views.items()}
    row = {}
    own = {"low": [], "mapped": []}
    for key in ("low", "mapped"):
        times, cpu = drag(app, win, key, events)
        row[key] = float(np.median(times[2:]))
        row[f"cpu {key}"] = float(np.median(cpu[2:]))
        for k in own:  # each event drew each LOD view once
            own[k].extend(win.row.views[k].frame_times[-events:])
        # The camera rests: the full-resolution view redraws (its frame time is shown).
        high = win.row.views["high"]
        n_high = high.frames
        if not settle(app, lambda: high.frames > n_high, 60):
            print("error: the original's view did not redraw after the drag")
            return None
    row.update({f"own {k}": float(np.median(v)) for k, v in own.items()})
    row["high"] = win.row.views["high"].frame_times[-1]
    row["bakes"] = {k: getattr(v.live.technique, "bakes", 0) - bakes0[k] for k, v in win.row.views.items()}
    return row


def startup_child(cache_dir: str, res: int) -> int:
    """Start the viewer as ``meshlab-vis view`` does; print when each view first drew."""
    from pathlib import Path

    from PySide6.QtCore import QSettings, QTimer
    from PySide6.QtWidgets import QApplication

    from meshlab_vis.commands.view import add_arguments, make_window
    from meshlab_vis.commands.inputs import INPUTS
    from meshlab_vis.defaults import VIEWER
    from meshlab_vis.pipeline.disk_cache import DiskCache

    app = QApplication(sys.argv[:1])
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args(["--faces", str(VIEWER.faces), "--res", str(res), "--samples", "1"])
    settings = QSettings(str(Path(cache_dir) / "viewer.ini"), QSettings.IniFormat)
    win = make_window(args, settings=settings, quiet_errors=True, disk_cache=DiskCache(Path(cache_dir)))
    marks = {}

    def drawn(view):
        if view.triangles:
            marks.setdefault(view.key, time.monotonic())
        # Done when every view shows its model, or the original does and no LOD is coming
        # (nothing cached: no pipeline job was started).
        if all(k in marks for k in win.row.views) or ("high" in marks and win.controller.lod is None
                                                       and win.controller.job is None):
            QTimer.singleShot(0, app.quit)

    for view in win.row.views.values():
        view.rendered.connect(drawn)
    QTimer.singleShot(120_000, app.quit)
    app.exec()
    c = win.controller
    print(json.dumps({"marks": marks, "loaded": c.cache.loaded, "ran": c.cache.ran, "errors": c.errors}))
    win.close()
    return 0


def run_startup(cache_dir: str, res: int) -> dict:
    env = dict(os.environ, MESHLAB_VIS_QUIET="1")
    start = time.monotonic()
    proc = subprocess.run([sys.executable, __file__, "--startup-child", cache_dir, "--res", str(res)],
                          capture_output=True, text=True, env=env, timeout=300)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["marks"] = {k: v - start for k, v in out["marks"].items()}
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--res", type=int, default=1024, help="map resolution of the LOD (default 1024)")
    p.add_argument("--events", type=int, default=12, help="mouse-move events per drag")
    p.add_argument("--rounds", type=int, default=3, help="rounds over the modes (figures: median over rounds)")
    p.add_argument("--shadows", nargs="*", default=list(MODES), help="techniques, key or key:kernel")
    p.add_argument("--startups", type=int, default=3, help="viewer starts timed")
    p.add_argument("--startup-child", metavar="CACHE_DIR", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.startup_child:
        return startup_child(args.startup_child, args.res)

    import tempfile
    from pathlib import Path

    import numpy as np
    from PySide6.QtCore import QSettings
    from PySide6.QtWidgets import QApplication

    from meshlab_vis.commands.view import check_display
    from meshlab_vis.defaults import VIEWER
    from meshlab_vis.pipeline.disk_cache import DiskCache
    from meshlab_vis.pipeline.options import Options
    from meshlab_vis.viewer.window import MainWindow

    check_display()
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    app = QApplication.instance() or QApplication(sys.argv[:1])
    scratch = tempfile.TemporaryDirectory()
    cache_dir = str(Path(scratch.name) / "cache")
    win = MainWindow(settings=QSettings(f"{scratch.name}/v.ini", QSettings.IniFormat), quiet_errors=True,
                     preload=True, disk_cache=DiskCache(Path(cache_dir)), source=INPUTS, auto_run=False)
    win.show()
    win.controller.job_failed.connect(lambda m: print("error:", m))
    if not wait_for(win.loaded, 300):
        return 1
    win.pipeline.set_options(Options(faces=VIEWER.faces, res=args.res, samples=1))
    t = time.perf_counter()
    win.run_pipeline()
    if not wait_for(win.lod_ready, 600) or win.controller.lod is None:
        return 1
    print(f"pipeline on the default model ({win.controller.high.n_faces:,} triangles): "
          f"{time.perf_counter() - t:.1f} s, LOD {win.controller.lod.low.n_faces} triangles, {args.res} px maps "
          "(written to the disk cache)")

    # Each view exactly 800 x 600: fix the render widgets' size and let the window fit them.
    size = (VIEWER.view_width, VIEWER.view_height)
    for view in win.row.views.values():
        view.canvas.setFixedSize(*size)
    # minimumSizeHint, not adjustSize: adjustSize caps a window at 2/3 of the screen.
    win.resize(win.minimumSizeHint())
    if not settle(app, lambda: all(v.window.GetSize() == size for v in win.row.views.values()), 60):
        got = {k: v.window.GetSize() for k, v in win.row.views.items()}
        screen = app.primaryScreen().size()
        print(f"error: the views did not reach {size[0]}x{size[1]} (got {got}; window {win.width()}x{win.height()}, "
              f"screen {screen.width()}x{screen.height()}: use a wider virtual screen)")
        return 1
    print("view sizes: "
          + ", ".join(f"{k} {v.window.GetSize()[0]}x{v.window.GetSize()[1]}" for k, v in win.row.views.items()))

    win.shading.select("normal_map")
    print("drag: ms from a mouse-move event to both LOD views' frames on screen (fps); own: one view's frame "
          "(render + swap), median; CPU/event: CPU time of all the viewer's threads per event (drag in LOD / "
          "in LOD+maps), which other work on the machine does not lengthen")
    print(f"{'shadows':<14s} {'drag in LOD':>18s} {'drag in LOD+maps':>18s} {'own LOD':>9s} {'own +maps':>9s}"
          f" {'original':>10s} {'CPU/event':>10s}  bakes  (fps in each round)")
    # Rounds over all the modes: a burst of other work on the machine then spoils one
    # round of a mode, not its figure (the median over rounds).
    rows = {spec: [] for spec in args.shadows}
    for _ in range(args.rounds):
        for spec in args.shadows:
            row = measure_mode(app, win, spec, args.events)
            if row is None:
                return 1
            rows[spec].append(row)
    worst = []
    for spec, runs in rows.items():
        m = {k: float(np.median([r[k] for r in runs])) for k in runs[0] if k != "bakes"}
        bakes = {k: sum(r["bakes"][k] for r in runs) for k in runs[0]["bakes"]}
        worst.append((spec, max(m["low"], m["mapped"])))
        print(f"{spec:<14s} {m['low'] * 1000:9.1f} ms {1 / m['low']:5.1f} "
              f"{m['mapped'] * 1000:9.1f} ms {1 / m['mapped']:5.1f} {m['own low'] * 1000:6.1f} ms "
              f"{m['own mapped'] * 1000:6.1f} ms {m['high']:8.2f} s {m['cpu low'] * 1000:6.0f}/{m['cpu mapped'] * 1000:.0f} ms"
              f"  {bakes}  rounds: "
              + " ".join(f"{1 / r['low']:.1f}/{1 / r['mapped']:.1f}" for r in runs), flush=True)
    slow = [s for s, t in worst if 1 / t < 10]
    print(f"goal: a drag redraws the LOD views at >= 10 fps (800x600 each): "
          f"{'met' if not slow else 'NOT met for ' + ', '.join(slow)}; bakes: shadow-map renders while only "
          "the camera moved (0: the map is reused)")
    win.close()

    print(f"startup, median of {args.startups} (process start to first frame; load average "
          f"{os.getloadavg()[0]:.2f}):")
    runs = [run_startup(cache_dir, args.res) for _ in range(args.startups)]
    for r in runs:
        if r["ran"] or r["errors"]:
            print(f"error: a cached start computed {r['ran']} / reported {r['errors']}")
            return 1
    every = float(np.median([max(r["marks"].values()) for r in runs]))
    model = float(np.median([r["marks"]["high"] for r in runs]))
    lods = float(np.median([min(r["marks"]["low"], r["marks"]["mapped"]) for r in runs]))
    print(f"  every view drawn (model and pipeline results cached): {every:.2f} s "
          f"(goal < 5 s: {'met' if every < 5 else 'NOT met'}); the original's view {model:.2f} s, "
          f"the LOD views {lods:.2f} s; runs: " + ", ".join(f"{max(r['marks'].values()):.2f}" for r in runs))
    fresh = run_startup(str(Path(scratch.name) / "fresh"), args.res)
    print(f"  first start (only the model file cached, nothing else): the original's view drawn after "
          f"{fresh['marks']['high']:.2f} s")
    scratch.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
