"""``meshlab-vis batch SPEC.toml``: a parameter sweep of the demo's chain over many
meshes on Dask (a local cluster of worker processes, or an existing scheduler), with a
results table, plots and a report; ``--resume`` runs only what is missing.

Exit status: 0 when every run succeeded, 3 when some failed (their rows say why), 2 for
a bad spec or options.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from meshlab_vis.commands.arguments import positive_int
from meshlab_vis.commands.inputs import INPUTS, load_input
from meshlab_vis.defaults import BATCH
from meshlab_vis.errors import OptionError
from meshlab_vis.pipeline import batch
from meshlab_vis.progress import Progress
from meshlab_vis.report.batch import write_results, write_run

#: Exit status when some runs failed.
SOME_FAILED = 3


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("spec", type=Path, metavar="SPEC.toml", help="the sweep: [batch] inputs, faces, res, samples, size")
    p.add_argument("--out", type=Path, default=Path(BATCH.out), help=f"output directory (default {BATCH.out})")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=positive_int, default=None,
                       help="worker processes of the local cluster (default: the core count)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on an existing Dask cluster (e.g. tcp://host:8786) instead of a local one")
    p.add_argument("--resume", action="store_true", help="keep the runs the output directory already holds")
    p.add_argument("--memory-limit", default=BATCH.memory_limit,
                   help=f"memory per local worker, e.g. 4GiB (default {BATCH.memory_limit}: memory / workers)")
    p.add_argument("--native-threads", type=positive_int, default=None,
                   help="threads per worker for numba, BLAS, libigl, llvmpipe and the image threads (default: cores / workers locally, "
                        "1 on a cluster's workers)")
    p.add_argument("--quiet", action="store_true", help="no progress display")


def run(args) -> int:
    import os

    spec = batch.read_spec(args.spec)
    files = batch.expand_inputs(spec, default_path=_default_model_path)
    runs = batch.plan_runs(spec, files)
    workers = args.workers or os.cpu_count() or 1
    start = time.perf_counter()
    display = RunsDisplay(len(runs), quiet=args.quiet)
    with _client(args, workers) as client:
        n_workers = len(client.scheduler_info(n_workers=-1)["workers"]) if args.scheduler else workers
        display.start(f"{len(runs)} runs on {n_workers} workers -> {args.out}")
        try:
            outcome = batch.run_batch(client, runs, args.out, write=write_run, resume=args.resume,
                                      on_row=display.row)
        finally:
            display.stop()
    summary = {"runs": len(runs), "ok": len(runs) - outcome.failed, "failed": outcome.failed, "ran": outcome.ran,
               "skipped": outcome.skipped, "workers": n_workers, "wall_s": time.perf_counter() - start,
               "spec": str(args.spec)}
    write_results(outcome.rows, args.out, summary)
    print(f"{summary['ok']}/{len(runs)} runs ok, {outcome.failed} failed ({outcome.ran} computed, "
          f"{outcome.skipped} kept) | {summary['wall_s']:.1f} s | {args.out}/report.html")
    return SOME_FAILED if outcome.failed else 0


def _default_model_path() -> Path:
    """The built-in model's file, built and cached first if needed (the workers read it)."""
    path = INPUTS.default_path()
    if not path.exists():
        print("building the default model once (~15 s)", file=sys.stderr)
        _, path = load_input(None, Progress(stream=None))
    return path


class _client:
    """A Dask client: to ``--scheduler``, or to a local cluster started here and closed
    on exit (its worker processes with it)."""

    def __init__(self, args, workers: int):
        self.args, self.workers = args, workers
        self.cluster = self.client = None

    def __enter__(self):
        from distributed import Client

        if self.args.scheduler:
            try:
                self.client = Client(self.args.scheduler, timeout="20s")
            except OSError as exc:
                raise OptionError(f"--scheduler {self.args.scheduler}: cannot connect ({exc}); start one with "
                                  f"`dask scheduler` and give the address it prints") from None
            env = batch.worker_environment(self.args.native_threads or 1)
            self.client.register_plugin(batch.WorkerEnvironment(env))
        else:
            self.cluster = batch.start_local_cluster(self.workers, memory_limit=self.args.memory_limit,
                                                     native_threads=self.args.native_threads)
            self.client = Client(self.cluster)
        # The workers' own output (Dask's logs, native libraries) goes to OUT/logs.
        self.client.register_plugin(batch.WorkerLog(self.args.out))
        self.client.register_plugin(batch.WorkerMainThread())
        return self.client

    def __exit__(self, *exc):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


class RunsDisplay:
    """Runs done, failures and time left: a live bar on a terminal (rich), one line per
    finished run otherwise (logs). Time left is extrapolated from the runs computed so
    far (rows kept by ``--resume`` take no time)."""

    def __init__(self, total: int, quiet: bool = False, stream=sys.stderr):
        self.total, self.quiet, self.stream = total, quiet, stream
        self.failed = self.computed = 0
        self._bar = self._task = None
        self._start = time.perf_counter()

    def start(self, title: str) -> None:
        self._start = time.perf_counter()
        if self.quiet:
            return
        print(f"meshlab-vis batch: {title}", file=self.stream, flush=True)
        if self.stream.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._bar = Progress(TextColumn("runs"), BarColumn(), MofNCompleteColumn(),
                                 TextColumn("[red]{task.fields[failed]} failed"), TimeElapsedColumn(),
                                 TextColumn("{task.fields[left]}"), console=Console(file=self.stream))
            self._task = self._bar.add_task("runs", total=self.total, failed=0, left="")
            self._bar.start()

    def time_left(self, done: int) -> str:
        if not self.computed:
            return ""
        seconds = (time.perf_counter() - self._start) / self.computed * (self.total - done)
        return f"~{seconds:.0f} s left"

    def row(self, row: dict, done: int, total: int, computed: bool = True) -> None:
        self.failed += row["status"] != "ok"
        self.computed += computed
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.update(self._task, completed=done, failed=self.failed, left=self.time_left(done))
            if row["status"] != "ok":
                self._bar.console.print(f"[red]error[/red] {Path(row['input']).name} faces={row['faces']}: "
                                        f"{row['error']}", markup=True, highlight=False)
            return
        what = (f"FLIP {row['flip_low']:.4f} -> {row['flip_mapped']:.4f}, {row['time_s']:.1f} s"
                if row["status"] == "ok" else f"error: {row['error']}")
        print(f"  [{done:>{len(str(total))}}/{total}] {Path(row['input']).name} faces={row['faces']} "
              f"res={row['res']} samples={row['samples']}: {what}{'' if computed else ' (kept)'} | "
              f"{self.failed} failed" + (f" | {self.time_left(done)}" if self.computed else ""),
              file=self.stream, flush=True)

    def stop(self) -> None:
        if self._bar is not None:
            self._bar.stop()
