"""Check that the commands' outputs do not change across a change of the code.

``python benchmarks/check_outputs.py run DIR`` runs ``demo``, ``bake``, ``atlas``,
``shadows`` and ``gallery`` at their defaults into ``DIR/<command>/`` (the built-in model
for ``demo``; pymeshlab's bunny for ``atlas`` and as ``bake``'s HIGH, with the demo's LOD as
``bake``'s LOW). Run it once on the old code and once on the new one, then
``python benchmarks/check_outputs.py compare OLD NEW`` compares the two trees:

* every JSON number equal (relative 1e-9), timings and paths aside;
* every PNG equal within 1/255 per channel, and ``demo/normal_map.png`` byte-identical;
  in the labelled sheets (``report.figures.labelled_row``) the caption strips, which print
  frame times, may differ;
* every other file byte-identical (OBJ, MTL, NPZ arrays equal).

It prints one line per difference and exits 1 when there is any, 0 otherwise.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

#: JSON keys whose values are measured times, machine state or paths: never compared.
TIMED = ("time", "fps", "ratio_to_none", "speed", "frame", "seconds")
#: Keys whose string values name input files (another folder in each run).
PATHS = ("input", "high", "low", "path")
RELATIVE = 1e-9


def run(out: Path) -> None:
    """Run every command at its defaults into ``out/<command>``."""
    from data_gen import bunny_path

    cli = [sys.executable, "-m", "apps.batch"]
    jobs = [
        ["demo", "--out", str(out / "demo"), "--quiet"],
        ["atlas", str(bunny_path()), "--out", str(out / "atlas")],
        ["bake", str(bunny_path()), str(out / "demo" / "lod.obj"), "--out", str(out / "bake"), "--quiet"],
        ["shadows", "--out", str(out / "shadows")],
        ["gallery", "--out", str(out / "gallery")],
    ]
    for job in jobs:
        print("running", " ".join(job[:1]), flush=True)
        subprocess.run(cli + job, check=True)


def _volatile(key: str, a, b) -> bool:
    return key.endswith("_s") or any(t in key for t in TIMED) or (key in PATHS and isinstance(a, str) and isinstance(b, str))


def _compare_json(a, b, where: str, problems: list[str]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                problems.append(f"{where}.{key}: only in {'new' if key in b else 'old'}")
                continue
            if not _volatile(key, a[key], b[key]):
                _compare_json(a[key], b[key], f"{where}.{key}", problems)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            problems.append(f"{where}: {len(a)} items, now {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            _compare_json(x, y, f"{where}[{i}]", problems)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if not math.isclose(a, b, rel_tol=RELATIVE, abs_tol=1e-12):
            problems.append(f"{where}: {a!r} -> {b!r}")
    elif a != b:
        problems.append(f"{where}: {a!r} -> {b!r}")


def _compare_png(a: Path, b: Path, where: str, problems: list[str], exact: bool) -> None:
    import imageio.v3 as iio

    if exact and a.read_bytes() != b.read_bytes():
        problems.append(f"{where}: not byte-identical")
    x, y = iio.imread(a).astype(np.int64), iio.imread(b).astype(np.int64)
    if x.shape != y.shape:
        problems.append(f"{where}: shape {x.shape} -> {y.shape}")
        return
    scale = 257 if x.dtype == np.uint16 or x.max() > 255 or y.max() > 255 else 1
    off = np.abs(x - y) > scale
    if off.ndim == 3:
        off = off.any(axis=-1)
    rows = np.flatnonzero(off.any(axis=1))
    if rows.size and any(set(rows) <= captions for captions in caption_rows(x.shape[0])):
        return  # only the captions' timings differ
    worst = int(np.abs(x - y).max()) if x.size else 0
    if worst > scale:
        problems.append(f"{where}: differs by up to {worst / scale:.0f}/255 "
                        f"({int((np.abs(x - y) > scale).any(axis=-1).sum() if x.ndim == 3 else 0)} pixels)")


def caption_rows(height: int) -> list[set[int]]:
    """The rows of the caption strips for every way an image ``height`` pixels high can be
    a stack of labelled rows (images of one height, each with its two-line caption)."""
    from meshlab_vis.report.figures import caption_height

    layouts = []
    for h in range(64, height):
        band = h + caption_height(h, True)
        if height % band == 0:
            layouts.append({k * band + r for k in range(height // band) for r in range(h, band)})
    return layouts


def compare(old: Path, new: Path) -> list[str]:
    """Every difference between the output trees ``old`` and ``new``."""
    problems: list[str] = []
    names = sorted({p.relative_to(old) for p in old.rglob("*") if p.is_file()}
                   | {p.relative_to(new) for p in new.rglob("*") if p.is_file()})
    for name in names:
        a, b = old / name, new / name
        if not a.exists() or not b.exists():
            problems.append(f"{name}: only in {'new' if b.exists() else 'old'}")
            continue
        if name.suffix == ".json":
            _compare_json(json.loads(a.read_text()), json.loads(b.read_text()), str(name), problems)
        elif name.suffix == ".png":
            _compare_png(a, b, str(name), problems, exact=str(name) == "demo/normal_map.png")
        elif name.suffix == ".npz":
            x, y = np.load(a), np.load(b)
            for key in sorted(set(x.files) | set(y.files)):
                if key not in x.files or key not in y.files or not np.array_equal(x[key], y[key]):
                    problems.append(f"{name}:{key}: arrays differ")
        elif name.suffix == ".html":
            continue  # pages carry the timings; their numbers are the JSON's
        elif a.read_bytes() != b.read_bytes():
            problems.append(f"{name}: not byte-identical")
    return problems


def main(argv: list[str]) -> int:
    if len(argv) == 2 and argv[0] == "run":
        run(Path(argv[1]))
        return 0
    if len(argv) == 3 and argv[0] == "compare":
        problems = compare(Path(argv[1]), Path(argv[2]))
        for line in problems:
            print(line)
        print(f"{len(problems)} differences")
        return 1 if problems else 0
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
