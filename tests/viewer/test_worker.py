"""Jobs on a worker thread: results, library errors, bugs, memory, cancelling, progress."""

from __future__ import annotations

import pytest

from meshlab_vis.errors import MeshlabVisError
from meshlab_vis.viewer.worker import Job

pytestmark = pytest.mark.qt


def _finish(qtbot, job, signal):
    with qtbot.waitSignal(signal, timeout=10_000) as blocker:
        job.start()
    assert job.wait(10_000)
    return blocker.args


def test_a_result_and_the_progress_come_back(qtbot):
    def work(progress):
        with progress.stage("count", "to three"):
            progress.update(0.5, "half")
        return 42

    job = Job("count", work)
    seen = []
    job.progressed.connect(lambda *args: seen.append(args))
    assert _finish(qtbot, job, job.succeeded) == [42]
    qtbot.waitUntil(lambda: len(seen) == 3, timeout=5000)
    assert seen == [("count", 0.0, "to three"), ("count", 0.5, "half"), ("count", 1.0, "to three")]


@pytest.mark.parametrize("error, message", [
    (MeshlabVisError("bad.obj: no faces"), "bad.obj: no faces"),
    (MemoryError(), "out of memory: lower the map resolution or samples"),
    (ZeroDivisionError("division by zero"), "internal error: ZeroDivisionError: division by zero"),
])
def test_failures_become_messages(qtbot, error, message):
    def work(progress):
        raise error

    job = Job("fail", work)
    assert _finish(qtbot, job, job.failed) == [message]


def test_cancel_stops_at_the_next_check(qtbot):
    import threading

    go = threading.Event()

    def work(progress):
        go.wait(10)
        progress.check()
        return "not cancelled"

    job = Job("wait", work)
    with qtbot.waitSignal(job.cancelled, timeout=10_000):
        job.start()
        job.cancel()
        go.set()
    assert job.wait(10_000)
