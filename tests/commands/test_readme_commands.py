"""Every command of the README's command table runs from a fresh state (an empty cache
directory) on a bundled sample at reduced sizes and exits 0.

The commands are read from the README's table, so a command added there (or to the CLI)
without a run here fails :func:`test_the_runs_cover_the_readme_table_and_the_cli`.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from data_gen import bunny_path
from meshlab_vis.cli import COMMANDS

README = Path(__file__).resolve().parents[2] / "README.md"


def _spec(out: str, high: str) -> str:
    """A one-run sweep of ``high`` at reduced sizes, written beside ``out``; its path."""
    spec = Path(out).parent / "sweep.toml"
    spec.write_text(f'[batch]\ninputs = ["{high}"]\nfaces = [200]\nres = [128]\nsamples = [1]\nsize = 128\n'
                    "frames = 1\n", encoding="utf-8")
    return str(spec)


#: Each command's reduced run: its arguments, given the folders ``out`` (for the command's
#: outputs), the sample ``high`` (pymeshlab's Stanford bunny) and ``low`` (a 200-face LOD
#: of it).
RUNS = {
    "demo": lambda out, high, low: ["demo", "--input", high, "--faces", "200", "--res", "128", "--samples", "1",
                                    "--size", "128", "--frames", "1", "--out", out],
    "info": lambda out, high, low: ["info", high],
    "bake": lambda out, high, low: ["bake", high, low, "--maps", "normal,height", "--res", "128", "--samples", "1",
                                    "--out", out],
    "atlas": lambda out, high, low: ["atlas", low, "--res", "128", "--out", out],
    "shadows": lambda out, high, low: ["shadows", "--quick", "--out", out],
    "gallery": lambda out, high, low: ["gallery", "--quick", "--out", out],
    "batch": lambda out, high, low: ["batch", _spec(out, high), "--out", out, "--workers", "1"],
    "view": lambda out, high, low: ["view", high, "--screenshot", f"{out}/view.png", "--faces", "200", "--res", "64",
                                    "--samples", "1", "--size", "1000x480"],
}

#: The runs that take longest (tens of seconds on two cores): each also runs in-process in
#: its own module's tests.
HEAVY = {"shadows", "gallery", "batch"}


def readme_commands() -> list[str]:
    """The commands named in the README's command table (its rows ``| `meshlab-vis NAME ...` |``)."""
    text = README.read_text(encoding="utf-8")
    section = text.split("## The commands", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^\| `meshlab-vis ([a-z][a-z0-9_-]*)", section, flags=re.MULTILINE)


def test_the_runs_cover_the_readme_table_and_the_cli():
    names = readme_commands()
    assert len(names) == len(set(names)) >= 8
    assert set(names) == set(COMMANDS), "the README's table and the CLI list different commands"
    assert set(names) == set(RUNS), "give every README command a reduced run in RUNS"


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    """The bundled sample and a 200-face LOD of it (OBJ files)."""
    from meshlab_vis.geometry.simplify import simplify
    from meshlab_vis.io.obj import save_obj
    from meshlab_vis.io.read import load_mesh

    folder = tmp_path_factory.mktemp("sample")
    low = folder / "low.obj"
    save_obj(simplify(load_mesh(bunny_path()), faces=200).mesh, low)
    return str(bunny_path()), str(low)


@pytest.mark.parametrize("name", [pytest.param(n, marks=[pytest.mark.heavy] if n in HEAVY else [])
                                  for n in readme_commands()])
def test_every_readme_command_exits_0_from_a_fresh_state(name, sample, tmp_path):
    if name == "view" and not os.environ.get("DISPLAY"):
        pytest.fail("`view` needs a display: run the suite under Xvfb (xvfb-run -a ...)")
    high, low = sample
    out = tmp_path / "out"
    # A fresh state: an empty cache (no default model, no viewer cache), piped output.
    env = dict(os.environ, MESHLAB_VIS_CACHE=str(tmp_path / "cache"))
    if name == "view":
        out.mkdir()
    args = RUNS[name](str(out), high, low)
    proc = subprocess.run([sys.executable, "-m", "meshlab_vis.cli", *args], capture_output=True, text=True,
                          env=env, timeout=600)
    assert proc.returncode == 0, f"{' '.join(args)}\n{proc.stderr[-3000:]}"
    assert "Traceback" not in proc.stderr and "Warning" not in proc.stderr, proc.stderr[-3000:]
    if name != "info":
        assert out.is_dir() and any(out.iterdir()), f"{name} wrote nothing into {out}"
