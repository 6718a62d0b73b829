"""The output checker finds what changed between two output trees, and only that."""

import importlib.util
import json
from pathlib import Path

import numpy as np

from meshlab_vis.io.images import write_png_atomic
from meshlab_vis.report.figures import caption_height, labelled_row

ROOT = Path(__file__).resolve().parents[2]


def _checker():
    spec = importlib.util.spec_from_file_location("check_outputs", ROOT / "benchmarks" / "check_outputs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _tree(root: Path, *, flip: float, pixel: int, caption: str, seconds: float) -> Path:
    root.mkdir()
    (root / "metrics.json").write_text(json.dumps({"flip": {"low": flip}, "timings_s": {"bake": seconds},
                                                   "input": str(root / "in.ply")}))
    image = np.full((64, 64, 3), 200, np.uint8)
    image[10, 10] = pixel
    write_png_atomic(root / "view.png", image)
    write_png_atomic(root / "sheet.png", labelled_row([image, image], ["a", "b"], [caption, caption]))
    return root


def test_same_numbers_and_pictures_are_no_difference(tmp_path):
    check = _checker()
    old = _tree(tmp_path / "old", flip=0.25, pixel=100, caption="frame 10 ms", seconds=1.0)
    new = _tree(tmp_path / "new", flip=0.25, pixel=101, caption="frame 99 ms", seconds=7.0)
    assert check.compare(old, new) == []  # 1/255, captions, timings and input paths aside


def test_a_changed_number_pixel_or_file_is_reported(tmp_path):
    check = _checker()
    old = _tree(tmp_path / "old", flip=0.25, pixel=100, caption="x", seconds=1.0)
    new = _tree(tmp_path / "new", flip=0.2500001, pixel=103, caption="x", seconds=1.0)
    (new / "extra.txt").write_text("more")
    problems = check.compare(old, new)
    assert any(p.startswith("metrics.json.flip.low") for p in problems)
    assert any(p.startswith("view.png: differs by up to 3/255") for p in problems)
    assert any(p.startswith("extra.txt: only in new") for p in problems)


def testcaption_rows_follow_the_sheet_layout():
    check = _checker()
    h = 64
    band = h + caption_height(h, True)
    assert any(captions == set(range(h, band)) for captions in check.caption_rows(band))
