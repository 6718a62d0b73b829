"""Output folders written atomically, and JSON.

Every output goes first into a staging directory; only when all files exist are they
renamed into place (each rename is atomic), so a failed run leaves the output as it was
and no file is ever half-written. :func:`staged_output` moves named files into an output
directory that may hold other files; :func:`staged_directory` replaces a whole directory.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from meshlab_vis.errors import OutputError


@contextmanager
def staged_output(out_dir: str | os.PathLike, names, inputs=()):
    """Yield a staging directory; on success move ``names`` (relative paths) into ``out_dir``.

    Raises :class:`OutputError` if an output would overwrite one of ``inputs`` or the
    directory cannot be created. On any exception the staging directory is removed and
    ``out_dir`` is untouched.
    """
    out = Path(out_dir)
    targets = {(out / n).resolve() for n in names}
    for path in inputs:
        if path is not None and Path(path).resolve() in targets:
            raise OutputError(f"the output {path} would overwrite the input; choose another --out directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output directory {out}: {exc.strerror}") from None
    if not os.access(out, os.W_OK):
        raise OutputError(f"the output directory {out} is not writable")
    stage = Path(tempfile.mkdtemp(prefix=".staging-", dir=out))
    try:
        yield stage
        missing = [n for n in names if not (stage / n).exists()]
        if missing:
            raise OutputError(f"internal: outputs not produced: {missing}")
        for n in names:
            (out / n).parent.mkdir(parents=True, exist_ok=True)
            os.replace(stage / n, out / n)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


@contextmanager
def staged_directory(out_dir: str | os.PathLike):
    """Yield a staging directory beside ``out_dir``; on success it replaces ``out_dir``
    whole (the old one is removed only after the new one is in place).

    Raises :class:`OutputError` if ``out_dir`` exists and is not a directory or its parent
    cannot be created. On any exception the staging directory is removed and ``out_dir``
    is untouched.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: exists and is not a directory")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output directory {out.parent}: {exc.strerror}") from None
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    try:
        yield stage
        if out.exists():
            old = out.with_name(out.name + f".old-{os.getpid()}")
            os.replace(out, old)
            os.replace(stage, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(stage, out)
    finally:
        if stage.exists():
            shutil.rmtree(stage, ignore_errors=True)


def write_json(path: Path, data: dict) -> None:
    def default(o):
        if isinstance(o, (np.floating, np.integer)):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, Path):
            return str(o)
        raise TypeError(type(o).__name__)

    def finite(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: finite(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [finite(v) for v in o]
        return o

    path.write_text(json.dumps(finite(data), indent=2, default=default) + "\n", encoding="utf-8")
