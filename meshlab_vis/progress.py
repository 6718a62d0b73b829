"""Progress reporting for long stages.

A :class:`Progress` is passed down to long-running stages. It prints one line per stage
to stderr (the CLI) or forwards to a callback (the Qt viewer's progress bar), records
the wall time of every stage, and can be cancelled from another thread.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager
from typing import Callable

from meshlab_vis.errors import MeshlabVisError


class Cancelled(MeshlabVisError):
    """The user cancelled a running job."""

    exit_code = 130


class Progress:
    """Stage timer and reporter.

    Parameters
    ----------
    callback : callable(stage: str, fraction: float, message: str) or None
        Called at stage start (fraction 0), on :meth:`update` and at stage end (1).
    stream : file or None
        Where to print one line per stage; ``None`` prints nothing.
    """

    def __init__(self, callback: Callable[[str, float, str], None] | None = None, stream=sys.stderr):
        self.callback = callback
        self.stream = stream
        self.timings: dict[str, float] = {}
        self._cancel = threading.Event()
        self._stage = ""

    def cancel(self) -> None:
        self._cancel.set()

    def check(self) -> None:
        """Raise :class:`Cancelled` if :meth:`cancel` was called."""
        if self._cancel.is_set():
            raise Cancelled("cancelled by the user")

    def update(self, fraction: float, message: str = "") -> None:
        self.check()
        if self.callback is not None:
            self.callback(self._stage, float(fraction), message)

    @contextmanager
    def stage(self, name: str, message: str = ""):
        """Time a stage; its wall time lands in ``timings[name]`` (accumulated)."""
        self.check()
        outer, self._stage = self._stage, name
        if self.stream is not None:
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
            if self.stream is not None:
                print(f"  {elapsed:6.2f} s", file=self.stream, flush=True)
        if self.callback is not None:
            self.callback(name, 1.0, message)


#: A Progress that reports nothing (library default).
def silent() -> Progress:
    return Progress(stream=None)
