"""Progress reporting for long stages.

A :class:`Progress` is passed down to long-running stages. It reports each stage to
stderr (the CLI) or forwards to a callback (the Qt viewer's progress bar), records the
wall time of every stage, and can be cancelled from another thread.

On a terminal the running stage is a live bar (rich): the fraction the stage reports
through :meth:`Progress.update`, the time spent and the time left at the rate so far;
each finished stage leaves the same one line the plain output has. Anywhere else (a
pipe, a file, ``MESHLAB_VIS_PROGRESS=lines``) the output is one line per stage,
``"  name         message  12.34 s"``, unchanged. :meth:`Progress.track` runs a loop
over items (a batch of files, say) as one stage whose bar advances per item.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from contextlib import contextmanager
from typing import Callable, Iterable, Iterator, TypeVar

from meshlab_vis.errors import MeshlabVisError

T = TypeVar("T")

#: ``MESHLAB_VIS_PROGRESS``: "bars" or "lines" forces a style; unset or "auto": bars on a
#: terminal, lines elsewhere.
STYLE_VARIABLE = "MESHLAB_VIS_PROGRESS"


class Cancelled(MeshlabVisError):
    """The user cancelled a running job."""

    exit_code = 130


def wants_bars(stream) -> bool:
    """Whether progress on ``stream`` is drawn as live bars: ``MESHLAB_VIS_PROGRESS`` says
    so, or it is unset (or "auto") and ``stream`` is a terminal that can redraw a line
    (not ``TERM=dumb``)."""
    style = os.environ.get(STYLE_VARIABLE, "auto").strip().lower()
    if style in ("bars", "lines"):
        return style == "bars" and stream is not None
    try:
        tty = stream is not None and stream.isatty()
    except (AttributeError, ValueError):  # no isatty, or a closed file
        tty = False
    return tty and os.environ.get("TERM", "") != "dumb"


class _Bars:
    """The live bars of the open stages on one terminal (rich), innermost last."""

    def __init__(self, stream):
        from rich.console import Console
        from rich.progress import BarColumn, Progress as RichProgress, TaskProgressColumn, TextColumn
        from rich.progress import TimeElapsedColumn, TimeRemainingColumn

        # A terminal by decision (``wants_bars`` or ``bars=True``): rich must not second-guess it.
        self.console = Console(file=stream, highlight=False, force_terminal=True)
        self.live = RichProgress(
            TextColumn("  {task.fields[name]:<12s} {task.description}", markup=False),
            BarColumn(bar_width=30), TaskProgressColumn(), TimeElapsedColumn(), TextColumn("left"),
            TimeRemainingColumn(), console=self.console, transient=True, refresh_per_second=8)
        self.tasks: list = []

    def open(self, name: str, message: str) -> None:
        if not self.tasks:
            self.live.start()
        self.tasks.append(self.live.add_task(message, total=1.0, name=name))

    def update(self, fraction: float, message: str) -> None:
        if self.tasks:
            fields = {"description": message} if message else {}
            self.live.update(self.tasks[-1], completed=max(0.0, min(1.0, fraction)), **fields)

    def close(self, line: str) -> None:
        self.live.remove_task(self.tasks.pop())
        self.print(line)
        if not self.tasks:
            self.live.stop()

    def print(self, line: str) -> None:
        self.console.print(line, markup=False, highlight=False, soft_wrap=True)


class Progress:
    """Stage timer and reporter.

    Parameters
    ----------
    callback : callable(stage: str, fraction: float, message: str) or None
        Called at stage start (fraction 0), on :meth:`update` and at stage end (1).
    stream : file or None
        Where stages are reported; ``None`` prints nothing.
    bars : bool or None
        Live bars (True) or one line per stage (False); None: bars when ``stream`` is a
        terminal (:func:`wants_bars`).

    Attributes
    ----------
    timings : dict of str -> float
        Wall time of each stage, seconds (accumulated over repeats of a name).
    """

    def __init__(self, callback: Callable[[str, float, str], None] | None = None, stream=sys.stderr, *,
                 bars: bool | None = None):
        self.callback = callback
        self.stream = stream
        self.timings: dict[str, float] = {}
        self._cancel = threading.Event()
        self._parent: Progress | None = None
        self._stage = ""
        use_bars = wants_bars(stream) if bars is None else (bars and stream is not None)
        self._bars = _Bars(stream) if use_bars else None

    def cancel(self) -> None:
        self._cancel.set()

    def check(self) -> None:
        """Raise :class:`Cancelled` if :meth:`cancel` was called."""
        if self._cancel.is_set() or (self._parent is not None and self._parent._cancel.is_set()):
            raise Cancelled("cancelled by the user")

    def update(self, fraction: float, message: str = "") -> None:
        """The running stage is ``fraction`` (0 to 1) done, now doing ``message``."""
        self.check()
        if self._bars is not None:
            self._bars.update(fraction, message)
        if self.callback is not None:
            self.callback(self._stage, float(fraction), message)

    def note(self, name: str, message: str) -> None:
        """One line of information in the stages' layout, e.g. ``note("up axis", "z")``
        (nothing without a stream; the callback is not called)."""
        line = f"  {name:<12s} {message}"
        if self._bars is not None:
            self._bars.print(line)
        elif self.stream is not None:
            print(line, file=self.stream, flush=True)

    @contextmanager
    def stage(self, name: str, message: str = ""):
        """Time a stage; its wall time lands in ``timings[name]`` (accumulated)."""
        self.check()
        outer, self._stage = self._stage, name
        if self._bars is not None:
            self._bars.open(name, message)
        elif self.stream is not None:
            print(f"  {name:<12s} {message}", end="", file=self.stream, flush=True)
        if self.callback is not None:
            self.callback(name, 0.0, message)
        start = time.perf_counter()
        try:
            yield self
        finally:
            elapsed = time.perf_counter() - start
            self.timings[name] = self.timings.get(name, 0.0) + elapsed
            self._stage = outer
            if self._bars is not None:
                self._bars.close(f"  {name:<12s} {message}  {elapsed:6.2f} s")
            elif self.stream is not None:
                print(f"  {elapsed:6.2f} s", file=self.stream, flush=True)
        if self.callback is not None:
            self.callback(name, 1.0, message)

    def detached(self) -> "Progress":
        """A Progress for work running beside this one's stages on another thread: it
        prints nothing and calls no callback, keeps its own ``timings``, and stops when
        this one is cancelled (or itself is, which leaves this one running)."""
        child = Progress(stream=None)
        child._parent = self
        return child

    def record(self, name: str, seconds: float, message: str = "") -> None:
        """Report a stage that ran beside the others (see :meth:`detached`): its wall
        time lands in ``timings[name]`` and its line says it overlapped."""
        self.timings[name] = self.timings.get(name, 0.0) + seconds
        self.note(name, f"{message}  {seconds:6.2f} s (beside the stages above)")

    def track(self, items: Iterable[T], name: str, *, total: int | None = None, message: str = "",
              label: Callable[[T], str] | None = None) -> Iterator[T]:
        """Yield ``items`` inside one stage ``name`` whose fraction advances per item.

        For batch runs: ``for path in progress.track(paths, "batch", label=str): ...``
        shows one bar over the whole batch with the time left (lines: one line for the
        stage). ``total``: the item count when ``items`` has no length; ``label(item)``:
        the text shown while an item runs (default ``"i/n"``). Cancelling stops before
        the next item.
        """
        if total is None:
            items = items if hasattr(items, "__len__") else list(items)
            total = len(items)
        with self.stage(name, message or f"{total} items"):
            for i, item in enumerate(items):
                self.update(i / max(total, 1), label(item) if label else f"{i + 1}/{total}")
                yield item
            self.update(1.0, f"{total}/{total}")


#: A Progress that reports nothing (library default).
def silent() -> Progress:
    return Progress(stream=None)
