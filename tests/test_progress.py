"""``progress.Progress``: one line per stage when the output is not a terminal (what the
commands print into pipes, unchanged), live bars with the time left on a terminal, loops
over items as one stage, cancelling."""

from __future__ import annotations

import io
import os
import re
import subprocess
import sys

import pytest

from meshlab_vis.progress import Cancelled, Progress, wants_bars

LINE = re.compile(r"^  (\S.{11}) (.*)  +\d+\.\d\d s$")


def test_lines_when_the_output_is_not_a_terminal(monkeypatch):
    monkeypatch.delenv("MESHLAB_VIS_PROGRESS", raising=False)
    out = io.StringIO()
    p = Progress(stream=out)
    assert p._bars is None
    with p.stage("simplify", "1,000 -> 10 faces"):
        p.update(0.5, "half way")
    p.note("up axis", "y: a note")
    with p.stage("bake"):
        pass
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("  simplify     1,000 -> 10 faces  ") and lines[0].endswith(" s")
    assert lines[1] == "  up axis      y: a note"
    assert LINE.match(lines[0]) and LINE.match(lines[2]) and len(lines) == 3
    assert set(p.timings) == {"simplify", "bake"}


def test_bars_on_a_terminal_leave_the_same_lines(monkeypatch):
    monkeypatch.delenv("MESHLAB_VIS_PROGRESS", raising=False)
    out = io.StringIO()
    p = Progress(stream=out, bars=True)
    with p.stage("bake", "normal map"):
        for i in range(5):
            p.update(i / 5, f"tracing {i}")
            p._bars.live.refresh()
    text = out.getvalue()
    assert "left" in text and "%" in text and "tracing" in text  # the live bar was drawn
    plain = re.sub(r"\x1b\[[0-9;?]*[a-zA-Z]", "", text)
    assert re.search(r"  bake         normal map  +\d+\.\d\d s", plain)


def test_the_style_follows_the_terminal_and_the_variable(monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.delenv("MESHLAB_VIS_PROGRESS", raising=False)
    monkeypatch.setenv("TERM", "xterm")
    assert wants_bars(Tty()) and not wants_bars(io.StringIO()) and not wants_bars(None)
    monkeypatch.setenv("TERM", "dumb")
    assert not wants_bars(Tty())
    monkeypatch.setenv("MESHLAB_VIS_PROGRESS", "lines")
    monkeypatch.setenv("TERM", "xterm")
    assert not wants_bars(Tty())
    monkeypatch.setenv("MESHLAB_VIS_PROGRESS", "bars")
    assert wants_bars(io.StringIO())


def test_a_real_terminal_gets_bars_and_a_pipe_gets_lines():
    code = ("from meshlab_vis.progress import Progress\nimport time\np = Progress()\n"
            "with p.stage('render high', '1024x1024'):\n    p.update(0.5, 'timing frames'); time.sleep(0.3)\n")
    env = {k: v for k, v in os.environ.items() if k != "MESHLAB_VIS_PROGRESS"} | {"TERM": "xterm"}
    piped = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert LINE.match(piped.stderr.splitlines()[0]) and "left" not in piped.stderr
    import pty

    leader, follower = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=follower, stdout=follower, env=env)
    os.close(follower)
    chunks = []
    while True:
        try:
            data = os.read(leader, 4096)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    assert proc.wait(timeout=60) == 0
    os.close(leader)
    text = b"".join(chunks).decode(errors="replace")
    assert "left" in text and "50%" in text and "timing frames" in text


def test_track_runs_items_as_one_stage_and_cancels_between_items():
    seen = []
    p = Progress(callback=lambda stage, fraction, message: seen.append((stage, fraction, message)), stream=None)
    assert list(p.track(iter("abc"), "batch", label=str.upper)) == ["a", "b", "c"]
    assert "batch" in p.timings
    fractions = [f for stage, f, _ in seen if stage == "batch"]
    assert fractions == sorted(fractions) and fractions[0] == 0.0 and fractions[-1] == 1.0
    assert ("batch", 1 / 3, "B") in seen
    done = []
    with pytest.raises(Cancelled):
        for item in p.track(range(10), "batch"):
            done.append(item)
            if item == 2:
                p.cancel()
    assert done == [0, 1, 2]
