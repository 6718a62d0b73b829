"""Long jobs (loading, the pipeline, exports) on a worker thread, cancellable.

A :class:`Job` runs ``fn(progress)`` on its own ``QThread``; the library's
:class:`~meshlab_vis.progress.Progress` forwards stage progress through a Qt signal (queued
to the UI thread) and :meth:`Job.cancel` sets its cancel flag, which the next
``progress.check()`` inside the library turns into :class:`Cancelled`.
"""

from __future__ import annotations

import traceback

from PySide6.QtCore import QObject, QThread, Signal

from meshlab_vis.errors import MeshlabVisError
from meshlab_vis.progress import Cancelled, Progress


class Job(QThread):
    """``fn(progress) -> result`` on a worker thread.

    Signals
    -------
    progressed(stage, fraction, message)
    succeeded(result)
    failed(message)
        A library error's message, or the exception's type and text for anything else.
    cancelled()
    """

    progressed = Signal(str, float, str)
    succeeded = Signal(object)
    failed = Signal(str)
    cancelled = Signal()

    def __init__(self, name: str, fn, parent: QObject | None = None):
        super().__init__(parent)
        self.name = name
        self.fn = fn
        self.progress = Progress(callback=self._report, stream=None)

    def _report(self, stage: str, fraction: float, message: str) -> None:
        self.progressed.emit(stage, fraction, message)

    def cancel(self) -> None:
        self.progress.cancel()

    def run(self) -> None:  # on the worker thread
        try:
            result = self.fn(self.progress)
        except Cancelled:
            self.cancelled.emit()
        except MeshlabVisError as exc:
            self.failed.emit(str(exc))
        except MemoryError:
            self.failed.emit("out of memory: lower the map resolution or samples")
        except Exception as exc:  # a bug: the message, the traceback on stderr
            traceback.print_exc()
            self.failed.emit(f"internal error: {type(exc).__name__}: {exc}")
        else:
            self.succeeded.emit(result)
