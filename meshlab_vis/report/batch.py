"""What a batch writes: each run's folder (the demo's files, its row, a thumbnail), the
results table (Parquet and CSV) and ``report.html`` with its plots.

Parquet through pyarrow: a typed, columnar file that pandas, polars, DuckDB and Spark
read as they are, with the column types fixed by one schema (an error row's missing
numbers stay nulls of the right type instead of turning a column into text, as they
would in the CSV); pyarrow writes it without pandas.
"""

from __future__ import annotations

import csv
import html
import io
import math
import os
import time
from pathlib import Path

import numpy as np

from meshlab_vis.defaults import BATCH
from meshlab_vis.io.images import write_png_atomic
from meshlab_vis.io.output import staged_directory, staged_output, write_json
from meshlab_vis.pipeline.batch import COLUMN_NAMES, COLUMNS, STAGE_COLUMNS
from meshlab_vis.report.demo import write_demo
from meshlab_vis.report.figures import downsample

RESULT_FILES = ("results.parquet", "results.csv", "batch.json", "report.html", "plots/flip_vs_faces.png",
                "plots/stage_times.png")
#: The table's columns in ``report.html`` (all of them are in the CSV and Parquet files).
HTML_COLUMNS = ("input", "faces", "res", "samples", "status", "low_faces", "flip_low", "flip_mapped", "flip_ratio",
                "hausdorff_max_rel", "frame_time_ratio", "time_s", "error")


def write_run(result, row: dict, run_dir: str | os.PathLike) -> None:
    """A finished run's folder, replaced whole and atomically: the demo's files
    (``report.demo.DEMO_FILES``), ``thumb.png`` (the comparison, ``BATCH.thumb_width``
    wide) and ``row.json`` (its row: written last, it marks the run as done). Adds
    the time this takes to ``row`` (``t_write``, ``time_s``)."""
    from PIL import Image

    start = time.perf_counter()
    with staged_directory(run_dir) as stage:
        write_demo(result, stage)
        with Image.open(stage / "comparison.png") as image:
            comparison = np.asarray(image.convert("RGB"))
        write_png_atomic(stage / "thumb.png", downsample(comparison, BATCH.thumb_width))
        row["t_write"] = time.perf_counter() - start
        row["time_s"] += row["t_write"]
        write_json(stage / "row.json", row)


def arrow_table(rows: list[dict]):
    """The rows as a ``pyarrow.Table`` with the schema of ``pipeline.batch.COLUMNS``."""
    import pyarrow as pa

    types = {"string": pa.string(), "int": pa.int64(), "float": pa.float64()}
    schema = pa.schema([(name, types[kind]) for name, kind in COLUMNS])
    clean = [{name: _finite(row.get(name)) for name in COLUMN_NAMES} for row in rows]
    return pa.Table.from_pylist(clean, schema=schema)


def _finite(value):
    return None if isinstance(value, float) and not math.isfinite(value) else value


def write_results(rows: list[dict], out_dir: str | os.PathLike, summary: dict) -> Path:
    """``results.parquet``, ``results.csv``, ``batch.json`` (``summary``: the counts),
    the plots and ``report.html``, all moved into ``out_dir`` together."""
    import pyarrow.parquet as pq

    out = Path(out_dir)
    with staged_output(out, RESULT_FILES) as stage:
        pq.write_table(arrow_table(rows), stage / "results.parquet")
        (stage / "results.csv").write_text(csv_text(rows), encoding="utf-8")
        write_json(stage / "batch.json", summary)
        (stage / "plots").mkdir()
        plot_flip(rows, stage / "plots" / "flip_vs_faces.png")
        plot_stage_times(rows, stage / "plots" / "stage_times.png")
        (stage / "report.html").write_text(report_html(rows, summary), encoding="utf-8")
    return out


def csv_text(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMN_NAMES, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if _finite(row.get(k)) is None else row.get(k)) for k in COLUMN_NAMES})
    return buffer.getvalue()


def _label(path: str) -> str:
    return Path(path).name


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_flip(rows: list[dict], path: Path) -> None:
    """FLIP against faces, one panel per input: the plain LOD (dashed) and the LOD with
    its normal map for each map size and sample count (solid), log-scaled faces."""
    plt = _pyplot()
    ok = [r for r in rows if r["status"] == "ok"]
    inputs = list(dict.fromkeys(r["input"] for r in rows))
    cols = min(3, max(1, len(inputs)))
    nrows = math.ceil(len(inputs) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.3 * nrows), squeeze=False, constrained_layout=True)
    maps = sorted({(r["res"], r["samples"]) for r in ok})
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, max(1, len(maps))))
    for ax, name in zip(axes.ravel(), inputs):
        mine = [r for r in ok if r["input"] == name]
        low = sorted({(r["faces"], r["flip_low"]) for r in mine})
        if low:
            ax.plot([f for f, _ in low], [v for _, v in low], "k--o", ms=3, lw=1, label="LOD")
        for colour, (res, samples) in zip(colours, maps):
            line = sorted((r["faces"], r["flip_mapped"]) for r in mine if (r["res"], r["samples"]) == (res, samples))
            if line:
                ax.plot([f for f, _ in line], [v for _, v in line], "-o", ms=3, color=colour,
                        label=f"+ map {res}², {samples} spp")
        ax.set_title(_label(name), fontsize=9)
        if not mine:
            ax.text(0.5, 0.5, "no run succeeded\n(see the table)", ha="center", va="center", transform=ax.transAxes)
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        ax.set_xscale("log")
        ax.set_xlabel("LOD faces")
        ax.set_ylabel("FLIP vs original")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes.ravel()[len(inputs):]:
        ax.set_visible(False)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_stage_times(rows: list[dict], path: Path) -> None:
    """Stage times of every finished run, stacked (shared stages count in each run)."""
    plt = _pyplot()
    ok = [r for r in rows if r["status"] == "ok"]
    stages = list(STAGE_COLUMNS)
    fig, ax = plt.subplots(figsize=(9, 0.5 + 0.22 * max(4, len(ok))), constrained_layout=True)
    left = np.zeros(len(ok))
    colours = plt.get_cmap("tab10")(np.arange(len(stages)) % 10)
    for colour, stage in zip(colours, stages):
        values = np.array([r[stage] or 0.0 for r in ok])
        ax.barh(np.arange(len(ok)), values, left=left, color=colour, label=stage[2:])
        left += values
    ax.set_yticks(np.arange(len(ok)),
                  [f"{_label(r['input'])} f{r['faces']} r{r['res']} s{r['samples']}" for r in ok], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("seconds")
    ax.legend(fontsize=7, ncol=len(stages), loc="lower center", bbox_to_anchor=(0.5, 1.0))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _cell(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return html.escape(str(value))


def report_html(rows: list[dict], summary: dict) -> str:
    """The batch's page: counts, the two plots, a thumbnail per run (linked to its own
    report) and the table."""
    thumbs = []
    for r in rows:
        if r["status"] != "ok":
            continue
        caption = (f"{html.escape(_label(r['input']))} · {r['faces']} faces · {r['res']}² · {r['samples']} spp<br>"
                   f"FLIP {r['flip_low']:.3f} → {r['flip_mapped']:.3f}")
        thumbs.append(f'<figure><a href="{r["run_dir"]}/report.html"><img src="{r["run_dir"]}/thumb.png" '
                      f'alt="{html.escape(r["key"])}"></a><figcaption>{caption}</figcaption></figure>')
    head = "".join(f"<th>{c}</th>" for c in HTML_COLUMNS)
    body = "".join(
        f'<tr class="{r["status"]}">' + "".join(
            f"<td>{_cell(_label(r[c]) if c == 'input' else r.get(c))}</td>" for c in HTML_COLUMNS) + "</tr>"
        for r in rows)
    counts = (f"{summary['runs']} runs: {summary['ok']} ok, {summary['failed']} failed; "
              f"{summary['ran']} computed, {summary['skipped']} kept from an earlier batch; "
              f"{summary['wall_s']:.1f} s on {html.escape(str(summary['workers']))} workers")
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>meshlab_vis batch report</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1500px}} img{{max-width:100%}}
table{{border-collapse:collapse;margin:1em 0;font-size:12px}} th,td{{border:1px solid #ccc;padding:3px 8px}}
th{{background:#f4f4f4}} tr.error td{{background:#fde8e8}}
figure{{display:inline-block;margin:4px;width:{BATCH.thumb_width}px;font-size:11px;vertical-align:top}}</style>
</head><body>
<h1>Batch: {len(rows)} runs</h1>
<p>{counts}. Table: <code>results.parquet</code>, <code>results.csv</code>.</p>
<h2>FLIP against faces</h2>
<img src="plots/flip_vs_faces.png" alt="FLIP against faces">
<h2>Stage times</h2>
<p>Shared stages (the load, and the LOD of runs that differ only in map size or samples) count in every run that
used them.</p>
<img src="plots/stage_times.png" alt="stage times">
<h2>Runs</h2>
<div>{''.join(thumbs)}</div>
<h2>Table</h2>
<table><tr>{head}</tr>{body}</table>
</body></html>
"""
