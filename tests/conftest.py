"""Shared fixtures: VTK errors and warnings fail tests, numpy float errors raise."""

from __future__ import annotations

import os

import numpy as np
import pytest

os.environ.setdefault("MESHLAB_VIS_QUIET", "1")

#: VTK warnings that say nothing about our code (the X fallback to EGL off-screen).
HARMLESS_VTK_WARNINGS = ("bad X server connection",)


@pytest.fixture(autouse=True)
def vtk_errors_fail():
    """Turn every VTK error (e.g. a shader compile failure) or warning into a failure."""
    import pyvista as pv

    with pv.VtkErrorCatcher(raise_errors=False, send_to_logging=False) as catcher:
        yield catcher
    problems = [
        e.alert if hasattr(e, "alert") else str(e)
        for e in list(catcher.error_events) + list(catcher.warning_events)
        if not any(h in str(e) for h in HARMLESS_VTK_WARNINGS)
    ]
    if problems:
        pytest.fail("VTK reported:\n" + "\n".join(str(p)[:2000] for p in problems))


@pytest.fixture(autouse=True)
def numpy_errors_raise():
    with np.errstate(all="raise", under="ignore"):
        yield


@pytest.fixture(scope="session", autouse=True)
def offscreen_pyvista():
    import pyvista as pv

    pv.OFF_SCREEN = True
    yield


#: The Khronos glTF-Validator, installed by ``make test`` (``make gltf-validator``).
GLTF_VALIDATOR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), ".npm", "node_modules")


def validate_glb(paths) -> None:
    """Fail unless every GLB file in ``paths`` passes the Khronos glTF-Validator with 0
    errors and 0 warnings."""
    import json
    import shutil
    import subprocess

    paths = [str(p) for p in paths]
    if not paths:
        return
    if shutil.which("node") is None or not os.path.isdir(os.path.join(GLTF_VALIDATOR, "gltf-validator")):
        pytest.fail("the glTF-Validator is not installed: run `make gltf-validator` (needs node and npm)")
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "validate_gltf.js")
    done = subprocess.run(["node", script, GLTF_VALIDATOR, *paths], capture_output=True, text=True, timeout=300)
    if done.returncode != 0:
        pytest.fail(f"glTF-Validator failed: {done.stderr[-2000:]}")
    for line in done.stdout.splitlines():
        report = json.loads(line)
        if report["errors"] or report["warnings"]:
            pytest.fail(f"{report['file']}: {report['errors']} errors, {report['warnings']} warnings:\n"
                        + "\n".join(report["messages"][:20]))


def written_by_the_project(path) -> bool:
    """True for a GLB whose JSON chunk names this project as its generator (the files the
    reader tests craft, broken on purpose, name none)."""
    import json
    import struct

    try:
        with open(path, "rb") as fh:
            head = fh.read(20)
            if len(head) < 20 or head[:4] != b"glTF":
                return False
            length = struct.unpack("<I", head[12:16])[0]
            doc = json.loads(fh.read(min(length, 1 << 24)))
    except (OSError, ValueError, struct.error):
        return False
    return isinstance(doc, dict) and isinstance(doc.get("asset"), dict) and doc["asset"].get("generator") == "meshlab_vis"


@pytest.fixture(autouse=True)
def glb_files_valid(request):
    """Every GLB the project writes into a test's ``tmp_path`` passes the glTF-Validator."""
    folder = request.getfixturevalue("tmp_path") if "tmp_path" in request.fixturenames else None
    yield
    if folder is not None:
        validate_glb([p for p in sorted(folder.rglob("*.glb")) if written_by_the_project(p)])
