"""Parameter sweeps on Dask: a TOML spec becomes a grid of runs of the one stage chain.

A spec names inputs and lists of face counts, map sizes and samples per texel; every
combination is one run of :func:`~meshlab_vis.pipeline.stages.run_stages` (simplify to
compare). On a Dask cluster (:func:`start_local_cluster`, or any scheduler's address):

* one ``load`` task per distinct input *content* reads and validates the file once and
  computes its vertex normals; every run of that input reads the mesh from it (Dask moves
  it to the worker that needs it, or runs the run where the mesh already is);
* where several runs share an input and a face count (they differ in map size or
  samples), one ``lod`` task simplifies and measures the Hausdorff distance once and its
  result is ``given`` to each of them; a run alone with its face count makes its LOD
  itself (one task less, nothing to move);
* one ``run`` task per distinct run key computes the rest of the chain, writes the run's
  files through the ``write`` function it is handed (atomically, under
  ``runs/<key>/``) and returns its row.

A run's key (:func:`run_key`) is the input file's content hash, the options and the
library version: the same file under another name is the same run, an edited file or a
new version is a new one. ``--resume`` keeps every run whose ``row.json`` says ``ok``.
Expected failures (a bad input file, options the input cannot take) come back as rows with
``status = "error"`` and the message; a worker that dies while running is Dask's to
handle: the task runs again on another worker (``distributed.scheduler.allowed-failures``
times).
"""

from __future__ import annotations

import ctypes.util
import dataclasses
import glob
import hashlib
import json
import os
import time
import tomllib
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from distributed import WorkerPlugin

from meshlab_vis import __version__
from meshlab_vis.defaults import BATCH
from meshlab_vis.errors import MeshlabVisError, OptionError
from meshlab_vis.pipeline.options import Options

#: Bump when what a run writes (or how its key is made) changes.
FORMAT = 1
#: The spec's ``[batch]`` keys: spec name -> (Options field or None, kind).
SPEC_KEYS = {
    "inputs": (None, "strings"),
    "faces": ("faces", "ints"),
    "res": ("res", "ints"),
    "samples": ("samples", "ints"),
    "size": ("view_size", "int"),
    "gutter": ("gutter", "int"),
    "frames": ("frame_repeats", "int"),
    "msaa": ("multi_samples", "int"),
    "shadows": ("shadows", "bool"),
    "method": ("method", "string"),
}
#: The stage-time columns of a row: column -> the ``Progress.timings`` names summed into it.
STAGE_COLUMNS = {
    "t_load": ("load",),
    "t_simplify": ("simplify",),
    "t_hausdorff": ("hausdorff",),
    "t_atlas": ("atlas",),
    "t_tangents": ("tangents",),
    "t_bake": ("bake",),
    "t_render": ("render high", "render low", "render mapped"),
    "t_compare": ("compare",),
    "t_write": ("write",),
}
#: Every column of the results table and its type (``report.batch`` maps these to the
#: Parquet schema; an error row has nulls where it has no value).
COLUMNS = (
    ("input", "string"), ("key", "string"), ("faces", "int"), ("res", "int"), ("samples", "int"),
    ("size", "int"), ("status", "string"), ("error", "string"),
    ("high_faces", "int"), ("low_faces", "int"),
    ("flip_low", "float"), ("flip_mapped", "float"), ("flip_ratio", "float"),
    ("ssim_low", "float"), ("ssim_mapped", "float"),
    ("hausdorff_max", "float"), ("hausdorff_mean", "float"), ("hausdorff_max_rel", "float"),
    ("frame_time_high", "float"), ("frame_time_mapped", "float"), ("frame_time_ratio", "float"),
    ("time_s", "float"), *((name, "float") for name in STAGE_COLUMNS),
    ("charts", "int"), ("worker", "string"), ("run_dir", "string"), ("version", "string"),
)
COLUMN_NAMES = tuple(name for name, _ in COLUMNS)
DEFAULT_INPUT = "default"


# -- the spec ---------------------------------------------------------------------------

@dataclass(frozen=True)
class BatchSpec:
    """A parsed spec: the input patterns as written, the grid's lists and the options
    every run shares (``base``: an Options whose faces / res / samples the grid replaces).

    Attributes
    ----------
    inputs : tuple of str
        Files, globs (relative to ``root``) or ``"default"``.
    faces, res, samples : tuple of int
    base : Options
    root : Path
        The spec file's directory.
    """

    inputs: tuple[str, ...]
    faces: tuple[int, ...]
    res: tuple[int, ...]
    samples: tuple[int, ...]
    base: Options
    root: Path

    @property
    def n_runs_per_input(self) -> int:
        return len(self.faces) * len(self.res) * len(self.samples)


def read_spec(path: str | os.PathLike) -> BatchSpec:
    """Read a TOML spec file; :class:`OptionError` naming the key for anything malformed."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise OptionError(f"{path}: no such spec file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise OptionError(f"{path}: cannot read the spec ({exc})") from None
    return parse_spec(text, path.resolve().parent, name=str(path))


def parse_spec(text: str, root: Path, name: str = "spec") -> BatchSpec:
    """Parse a spec's TOML ``text``; relative input paths are relative to ``root``."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise OptionError(f"{name}: not valid TOML ({exc})") from None
    if set(data) != {"batch"} or not isinstance(data["batch"], dict):
        raise OptionError(f"{name}: put the grid in one [batch] table (found {sorted(data) or 'nothing'})")
    table = data["batch"]
    unknown = sorted(set(table) - set(SPEC_KEYS))
    if unknown:
        raise OptionError(f"{name}: unknown key(s) {unknown} in [batch]; known: {sorted(SPEC_KEYS)}")
    values = {key: _spec_value(name, key, table[key], SPEC_KEYS[key][1]) for key in table}
    if "inputs" not in values:
        raise OptionError(f'{name}: [batch] needs inputs = [...] (files, globs or "default")')
    fields = {SPEC_KEYS[key][0]: value for key, value in values.items() if SPEC_KEYS[key][1] not in ("ints", "strings")}
    base = Options(**{"view_size": BATCH.view_size, **fields})
    grid = {key: tuple(dict.fromkeys(values.get(key, getattr(BATCH, key)))) for key in ("faces", "res", "samples")}
    spec = BatchSpec(inputs=tuple(dict.fromkeys(values["inputs"])), base=base, root=Path(root), **grid)
    for res in spec.res:  # every map size and sample count once, before any work
        for samples in spec.samples:
            dataclasses.replace(base, res=res, samples=samples).validate()
    for faces in spec.faces:
        if faces < 4:
            raise OptionError(f"{name}: faces = {faces}: need at least 4 faces for a closed LOD")
    return spec


def _spec_value(name: str, key: str, value, kind: str):
    where = f"{name}: [batch] {key}"
    if kind in ("ints", "strings"):
        items = value if isinstance(value, list) else [value]
        if not items:
            raise OptionError(f"{where} is empty; give at least one value")
        want = str if kind == "strings" else int
        if not all(isinstance(v, want) and not isinstance(v, bool) for v in items):
            raise OptionError(f"{where} = {value!r}: give {'strings' if want is str else 'whole numbers'}")
        if want is int and min(items) <= 0:
            raise OptionError(f"{where} = {value!r}: give positive numbers")
        return items
    want = {"int": int, "bool": bool, "string": str}[kind]
    if not isinstance(value, want) or (want is int and isinstance(value, bool)):
        raise OptionError(f"{where} = {value!r}: give a {'whole number' if want is int else want.__name__}")
    return value


# -- the grid ---------------------------------------------------------------------------

@dataclass(frozen=True)
class RunSpec:
    """One run of the grid.

    Attributes
    ----------
    input : str
        The input file as the results name it.
    options : Options
    digest : str or None
        The input file's content hash; None when the file cannot be read.
    problem : str or None
        Why the input cannot be read (the run's row is an error without any work).
    """

    input: str
    options: Options
    digest: str | None
    problem: str | None = None

    @property
    def key(self) -> str | None:
        return None if self.digest is None else run_key(self.digest, self.options)


def expand_inputs(spec: BatchSpec, default_path: Callable[[], Path]) -> list[str]:
    """The spec's inputs as files, in order, each once: globs expanded (sorted), paths
    relative to the spec's folder, ``"default"`` -> ``default_path()``.

    A glob that matches nothing is an :class:`OptionError` (a typo would otherwise run an
    empty grid); a plain path that does not exist stays, so that its rows report it.
    """
    files: list[str] = []
    for pattern in spec.inputs:
        if pattern == DEFAULT_INPUT:
            files.append(str(default_path()))
            continue
        full = Path(pattern).expanduser()
        full = full if full.is_absolute() else spec.root / full
        if glob.has_magic(str(full)):
            matches = sorted(p for p in glob.glob(str(full), recursive=True) if Path(p).is_file())
            if not matches:
                raise OptionError(f"inputs: {pattern!r} matches no file (relative paths start at {spec.root})")
            files.extend(matches)
        else:
            files.append(str(full))
    return list(dict.fromkeys(files))


def input_digest(path: str | os.PathLike) -> str:
    """The BLAKE2b hash (hex, 32 characters) of a file's bytes; OSError if unreadable."""
    h = hashlib.blake2b(digest_size=16)
    with open(path, "rb") as f:
        while chunk := f.read(1 << 22):
            h.update(chunk)
    return h.hexdigest()


def run_key(digest: str, options: Options) -> str:
    """A run's key: its options as a readable prefix and a hash of the input's content,
    every option and the library version (``f500_r1024_s4_<16 hex>``)."""
    fields = json.dumps(dataclasses.asdict(options), sort_keys=True, default=repr)
    h = hashlib.blake2b(f"{FORMAT}|{__version__}|{digest}|{fields}".encode(), digest_size=8).hexdigest()
    return f"f{options.faces}_r{options.res}_s{options.samples}_{h}"


def plan_runs(spec: BatchSpec, files: Iterable[str]) -> list[RunSpec]:
    """Every run of the grid, input by input, then faces, map size, samples."""
    runs = []
    for file in files:
        try:
            digest, problem = input_digest(file), None
        except OSError as exc:
            digest, problem = None, f"{file}: cannot read the input ({exc.strerror or exc})"
        for faces in spec.faces:
            for res in spec.res:
                for samples in spec.samples:
                    options = dataclasses.replace(spec.base, faces=faces, res=res, samples=samples)
                    runs.append(RunSpec(input=file, options=options, digest=digest, problem=problem))
    if len(runs) > BATCH.max_runs:
        raise OptionError(f"the spec asks for {len(runs):,} runs (at most {BATCH.max_runs:,}); shorten its lists")
    return runs


# -- rows -------------------------------------------------------------------------------

def empty_row(run: RunSpec) -> dict:
    """A row with the run's identity and nulls elsewhere."""
    row = dict.fromkeys(COLUMN_NAMES)
    o = run.options
    row.update(input=run.input, key=run.key, faces=o.faces, res=o.res, samples=o.samples, size=o.view_size,
               version=__version__)
    return row


def error_row(run: RunSpec, message: str) -> dict:
    return {**empty_row(run), "status": "error", "error": message}


def result_row(run: RunSpec, result, timings: dict, worker: str | None) -> dict:
    """The row of a finished run (``result``: a ``pipeline.demo.DemoResult``)."""
    m = result.metrics
    row = empty_row(run)
    row.update(
        status="ok", error="", high_faces=m["high_faces"], low_faces=m["low_faces"],
        flip_low=m["flip"]["low"], flip_mapped=m["flip"]["mapped"], flip_ratio=m["flip_ratio_mapped_to_low"],
        ssim_low=m["ssim"]["low"], ssim_mapped=m["ssim"]["mapped"],
        hausdorff_max=m["hausdorff"]["max"], hausdorff_mean=m["hausdorff"]["mean"],
        hausdorff_max_rel=m["hausdorff"]["max"] / max(result.high.bbox_diagonal(), 1e-300),
        frame_time_high=m["frame_time_s"]["high"], frame_time_mapped=m["frame_time_s"]["mapped"],
        frame_time_ratio=m["frame_time_ratio_mapped_to_high"], charts=m["atlas"]["charts"], worker=worker,
        run_dir=f"runs/{run.key}",
    )
    for column, names in STAGE_COLUMNS.items():
        row[column] = sum(timings.get(name, 0.0) for name in names)
    row["time_s"] = sum(v for k, v in row.items() if k.startswith("t_") and k != "t_load")
    return row


# -- the tasks (run on the workers) ----------------------------------------------------

@dataclass(frozen=True, eq=False)
class Loaded:
    """A load task's result: the validated mesh with vertex normals, or why not."""

    mesh: object | None
    error: str | None
    seconds: float


@dataclass(frozen=True, eq=False)
class SharedLod:
    """An ``lod`` task's result: ``simplify`` and ``hausdorff`` for ``run_stages``'s
    ``given``, their timings, or why not."""

    given: dict | None
    timings: dict
    error: str | None


def _message(exc: BaseException) -> str:
    if isinstance(exc, MeshlabVisError):
        return str(exc)
    if isinstance(exc, MemoryError):
        return "out of memory; lower res, samples or size, or raise --memory-limit"
    return f"internal error: {type(exc).__name__}: {exc}"


def limit_threads() -> None:
    """Hold numba's parallel loops to ``$NUMBA_NUM_THREADS`` threads in this process.

    The worker's environment (:func:`worker_environment`) is applied after the worker
    process has started, so numba may have started its pool with one thread per core
    already; ``numba.set_num_threads`` lowers the count its loops use.
    """
    import numba

    from meshlab_vis.geometry import rays

    if "NUMBA_NUM_THREADS" in os.environ:
        numba.set_num_threads(min(rays.n_threads(), numba.config.NUMBA_NUM_THREADS))


def load_task(path: str) -> Loaded:
    """Read and validate ``path`` (any format ``io.read.load_mesh`` reads) and compute its
    vertex normals once for every run of it."""
    from meshlab_vis.geometry.normals import vertex_normals
    from meshlab_vis.io.read import load_mesh

    limit_threads()
    start = time.perf_counter()
    try:
        mesh = load_mesh(path)
        if mesh.N is None:
            mesh = mesh.replace(N=vertex_normals(mesh.V, mesh.F))
    except Exception as exc:  # every failure becomes the rows' message
        return Loaded(None, _message(exc), time.perf_counter() - start)
    return Loaded(mesh, None, time.perf_counter() - start)


def lod_task(loaded: Loaded, options: Options) -> SharedLod:
    """The ``simplify`` and ``hausdorff`` stages of ``loaded`` for ``options.faces``."""
    from meshlab_vis.geometry import rays
    from meshlab_vis.pipeline.stages import run_stages
    from meshlab_vis.progress import Progress

    if loaded.error is not None:
        return SharedLod(None, {}, loaded.error)
    limit_threads()
    progress = Progress(stream=None)
    try:
        given = run_stages(loaded.mesh, options, until="hausdorff", progress=progress,
                           overlap=rays.n_threads() > 1)
    except Exception as exc:
        return SharedLod(None, {}, _message(exc))
    return SharedLod(given, dict(progress.timings), None)


def run_task(loaded: Loaded, lod: SharedLod | None, run: RunSpec, out_dir: str, write: Callable) -> dict:
    """The rest of the chain for ``run``, its files written by ``write(result, row,
    run_dir)`` into ``out_dir/runs/<key>`` (which adds its own time to the row as
    ``t_write``); returns the row (an error row on failure)."""
    from meshlab_vis.pipeline.demo import comparison_result
    from meshlab_vis.geometry import rays
    from meshlab_vis.pipeline.stages import LodResult, run_stages
    from meshlab_vis.progress import Progress

    if loaded.error is not None or (lod is not None and lod.error is not None):
        return error_row(run, loaded.error or lod.error)
    limit_threads()
    progress = Progress(stream=None)
    progress.timings["load"] = loaded.seconds
    if lod is not None:
        progress.timings.update(lod.timings)
    try:
        # A worker held to one thread runs the stages in turn (no view drawn beside them).
        results = run_stages(loaded.mesh, run.options, given=lod.given if lod is not None else None,
                             progress=progress, overlap=rays.n_threads() > 1)
        image_metrics, error_maps = results["compare"]
        result = comparison_result(run.options, Path(run.input), loaded.mesh, LodResult.from_results(results),
                                   results["render"], progress, image_metrics=image_metrics,
                                   error_maps=error_maps)
        row = result_row(run, result, progress.timings, _worker_address())
        write(result, row, Path(out_dir) / "runs" / run.key)
    except Exception as exc:
        return error_row(run, _message(exc))
    return row


def _worker_address() -> str | None:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):  # not on a Dask worker (a plain process)
        return None


# -- resume -----------------------------------------------------------------------------

def finished_row(out_dir: str | os.PathLike, key: str) -> dict | None:
    """The stored row of a finished run (``runs/<key>/row.json`` with status ok), or None."""
    try:
        row = json.loads((Path(out_dir) / "runs" / key / "row.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return row if isinstance(row, dict) and row.get("status") == "ok" and row.get("key") == key else None


def remove_stale_staging(out_dir: str | os.PathLike) -> None:
    """Remove the staging folders of runs that did not finish (a worker or the client
    killed while writing); only when no run of this batch is in flight."""
    import shutil

    runs = Path(out_dir) / "runs"
    for stale in list(runs.glob(".*.tmp-*")) + list(runs.glob("*.old-*")):
        shutil.rmtree(stale, ignore_errors=True)


# -- Dask -------------------------------------------------------------------------------

def headless_window() -> str | None:
    """The VTK render window class worker processes use: ``$VTK_DEFAULT_OPENGL_WINDOW``
    when set, else EGL (Mesa's libEGL renders without a display, on llvmpipe without a
    GPU), else OSMesa (Debian's libosmesa6), else None (VTK's own choice)."""
    chosen = os.environ.get("VTK_DEFAULT_OPENGL_WINDOW")
    if chosen:
        return chosen
    if ctypes.util.find_library("EGL"):
        return "vtkEGLRenderWindow"
    if ctypes.util.find_library("OSMesa"):
        return "vtkOSOpenGLRenderWindow"
    return None


def worker_environment(native_threads: int) -> dict[str, str]:
    """Environment of a worker process: ``native_threads`` threads for numba, BLAS /
    OpenMP, libigl's parallel loops (its distance queries and solvers) and Mesa's
    llvmpipe (so N single-threaded workers use N cores instead of each starting one
    thread per core), and a render window that needs no X server."""
    n = str(max(1, int(native_threads)))
    env = {name: n for name in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                "MKL_NUM_THREADS", "IGL_NUM_THREADS", "LP_NUM_THREADS")}
    window = headless_window()
    if window:
        env["VTK_DEFAULT_OPENGL_WINDOW"] = window
    return env


def native_threads_for(workers: int) -> int:
    """Threads per worker for the native libraries: the machine's cores shared out."""
    return max(1, (os.cpu_count() or 1) // max(1, workers))


def start_local_cluster(workers: int, *, memory_limit: str = BATCH.memory_limit, native_threads: int | None = None):
    """A Dask ``LocalCluster`` of ``workers`` processes with one task thread each (a
    nanny per worker restarts it if it dies or passes ``memory_limit``); returns the
    cluster (``distributed.Client(cluster)`` connects to it)."""
    import logging

    from distributed import LocalCluster

    if workers < 1:
        raise OptionError(f"--workers {workers}: give at least 1")
    env = worker_environment(native_threads or native_threads_for(workers))
    try:
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, memory_limit=memory_limit,
                            env=env, dashboard_address=":0", silence_logs=logging.ERROR)
    except ValueError as exc:  # a memory limit Dask cannot parse
        raise OptionError(f"--memory-limit {memory_limit!r}: {exc}; give e.g. 4GiB or auto") from None


class WorkerEnvironment(WorkerPlugin):
    """A Dask worker plugin that sets :func:`worker_environment` on workers started
    elsewhere (``dask worker ...``) where the variables are not set yet: before the
    first task imports numba and VTK on that worker."""

    name = "meshlab-vis-environment"

    def __init__(self, env: dict[str, str]):
        self.env = dict(env)

    def setup(self, worker):
        for name, value in self.env.items():
            os.environ.setdefault(name, value)


class WorkerMainThread(WorkerPlugin):
    """A Dask worker plugin that sets up pymeshlab on the worker's main thread (the one
    that runs its event loop and lives until the process exits) before any task runs
    it on the task thread (:func:`~meshlab_vis.geometry.simplify.init_pymeshlab_on_main_thread`:
    set up on a task thread, pymeshlab's state made the worker process abort at exit)."""

    name = "meshlab-vis-main-thread"

    def setup(self, worker):
        from meshlab_vis.geometry.simplify import init_pymeshlab_on_main_thread

        init_pymeshlab_on_main_thread()


class WorkerLog(WorkerPlugin):
    """A Dask worker plugin that sends the worker process's standard error (its logs,
    and whatever its native libraries print, down to a crash at exit) to
    ``OUT/logs/worker-<pid>.log`` instead of the batch command's terminal."""

    name = "meshlab-vis-log"

    def __init__(self, out_dir: str | os.PathLike):
        self.folder = str(Path(out_dir) / "logs")

    def setup(self, worker):
        import sys

        try:
            os.makedirs(self.folder, exist_ok=True)
            fd = os.open(os.path.join(self.folder, f"worker-{os.getpid()}.log"),
                         os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        except OSError:
            return  # an output folder this worker cannot reach: keep its own stderr
        sys.stderr.flush()
        os.dup2(fd, 2)
        os.close(fd)


@dataclass
class BatchOutcome:
    """What :func:`run_batch` did: every run's row in grid order, and the counts."""

    rows: list[dict]
    skipped: int
    ran: int

    @property
    def failed(self) -> int:
        return sum(row["status"] != "ok" for row in self.rows)


def run_batch(client, runs: list[RunSpec], out_dir: str | os.PathLike, *, write: Callable, resume: bool = False,
              on_row: Callable[[dict, int, int], None] | None = None) -> BatchOutcome:
    """Run ``runs`` on the cluster ``client`` is connected to; the rows in ``runs``'s order.

    Parameters
    ----------
    write : callable(result, row, run_dir)
        Writes a finished run's files (runs on the workers; ``report.batch.write_run``).
    resume : bool
        Keep the runs ``out_dir/runs`` already holds (:func:`finished_row`).
    on_row : callable(row, done, total, computed) or None
        Called in the client as each row arrives (the progress display); ``computed``
        is False for rows known without running anything (kept by ``resume``, or an
        input that cannot be read).
    """
    from distributed import as_completed

    out_dir = str(Path(out_dir).resolve())
    rows: list[dict | None] = [None] * len(runs)
    by_key: dict[str, list[int]] = {}
    total, done = len(runs), 0

    def deliver(index: int, row: dict, computed: bool) -> None:
        nonlocal done
        rows[index] = {**row, "input": runs[index].input}
        done += 1
        if on_row is not None:
            on_row(rows[index], done, total, computed)

    for i, run in enumerate(runs):
        if run.problem is not None:
            deliver(i, error_row(run, run.problem), False)
        else:
            by_key.setdefault(run.key, []).append(i)
    skipped = 0
    if resume:
        for key in list(by_key):
            row = finished_row(out_dir, key)
            if row is not None:
                for i in by_key.pop(key):
                    deliver(i, row, False)
                    skipped += 1
    todo = [runs[indices[0]] for indices in by_key.values()]
    futures = _submit(client, todo, out_dir, write, token=uuid.uuid4().hex[:8])
    try:
        for future in as_completed(futures):
            run = futures[future]
            try:
                row = future.result()
            except Exception as exc:  # the task could not finish: its worker died too often
                row = error_row(run, _lost_message(exc))
            for i in by_key[run.key]:
                deliver(i, row, True)
    finally:
        client.cancel(list(futures))
    remove_stale_staging(out_dir)
    return BatchOutcome(rows=rows, skipped=skipped, ran=len(todo))


def _submit(client, todo: list[RunSpec], out_dir: str, write: Callable, token: str) -> dict:
    """Submit the load, lod and run tasks of ``todo``; run future -> RunSpec. ``token``
    makes the task keys this batch's own (a batch never picks up another's results).

    Priorities: every load first (the meshes are what everything waits for), then runs
    by decreasing expected cost (input file size, then texels x samples), so the longest
    runs start first and the last ones to finish are short.
    """
    loads, lods, futures = {}, {}, {}
    shared = {}
    for run in todo:
        shared[(run.digest, run.options.faces)] = shared.get((run.digest, run.options.faces), 0) + 1
    sizes = {run.digest: _size(run.input) for run in todo}
    order = sorted(todo, key=lambda r: (sizes[r.digest], r.options.res ** 2 * r.options.samples), reverse=True)
    for rank, run in enumerate(order):
        priority = len(order) - rank
        if run.digest not in loads:
            loads[run.digest] = client.submit(load_task, run.input, key=f"load-{run.digest}-{token}",
                                              priority=len(order) + 1 + priority, pure=False)
        lod = None
        lod_key = (run.digest, run.options.faces)
        if shared[lod_key] > 1:
            if lod_key not in lods:
                lods[lod_key] = client.submit(lod_task, loads[run.digest], run.options,
                                              key=f"lod-{run.digest}-{run.options.faces}-{token}", priority=priority,
                                              pure=False)
            lod = lods[lod_key]
        future = client.submit(run_task, loads[run.digest], lod, run, out_dir, write, key=f"run-{run.key}-{token}",
                               priority=priority, pure=False)
        futures[future] = run
    return futures


def _size(path: str) -> int:
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


def _lost_message(exc: BaseException) -> str:
    name = type(exc).__name__
    if name == "KilledWorker":
        return ("the workers running it died repeatedly (killed, or over the memory limit: raise --memory-limit "
                "or lower res, samples or size)")
    return f"lost: {name}: {exc}"
