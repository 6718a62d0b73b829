"""Every command that takes an input, on hostile files (near-float-limit coordinates, NaN,
truncated binaries, headers declaring billions of elements, index 0, bad UTF-8, ...),
with warnings as errors: one line ``error: ...``, exit status 2, no output files, no
warning text."""

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io"))
from hostile_files import hostile_files, write_hostile_files  # noqa: E402

from data_gen import bunny_path  # noqa: E402
from meshlab_vis.cli import main  # noqa: E402

NAMES = sorted(hostile_files())


def command(name: str, path: Path, out: Path) -> list[str]:
    """The command line of ``name`` on the input ``path`` at tiny sizes."""
    small = str(bunny_path())
    return {
        "info": ["info", str(path)],
        "info-weld": ["info", "--weld", str(path)],
        "demo": ["demo", "--input", str(path), "--faces", "50", "--res", "32", "--size", "64", "--frames", "1",
                 "--no-shadows", "--quiet", "--out", str(out)],
        "bake-high": ["bake", str(path), small, "--res", "32", "--quiet", "--out", str(out)],
        "bake-low": ["bake", small, str(path), "--res", "32", "--quiet", "--out", str(out)],
        "atlas": ["atlas", str(path), "--res", "64", "--quiet", "--out", str(out)],
    }[name]


COMMANDS = ("info", "info-weld", "demo", "bake-high", "bake-low", "atlas")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    return write_hostile_files(tmp_path_factory.mktemp("hostile"))


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("cmd", COMMANDS)
@pytest.mark.parametrize("name", NAMES)
def test_hostile_file_gets_one_line_error(files, tmp_path, capsys, cmd, name):
    out = tmp_path / "out"
    status = main(command(cmd, files[name], out))
    captured = capsys.readouterr()
    lines = [ln for ln in captured.err.splitlines() if ln.strip()]
    assert status == 2, captured.err
    assert len(lines) == 1 and lines[0].startswith("error: ") and name in lines[0], captured.err
    assert "warning" not in captured.err.lower() and "Traceback" not in captured.err
    assert captured.out == ""
    assert not out.exists()


@pytest.mark.parametrize("cmd, name", list(zip(COMMANDS, ("near_max.obj", "billions.ply", "truncated.glb",
                                                   "overflow_scale.glb", "index0.obj", "float32_max.stl"))))
def test_hostile_files_end_to_end_with_python_warnings_as_errors(files, tmp_path, cmd, name):
    """A real process with ``-W error``: nothing but the one error line on stderr."""
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-W", "error", "-m", "meshlab_vis.cli", *command(cmd, files[name], out)],
                         capture_output=True, text=True, timeout=120)
    lines = [ln for ln in run.stderr.splitlines() if ln.strip()]
    assert run.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: "), run.stderr
    assert run.stdout == "" and not out.exists()
