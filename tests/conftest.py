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


from gltf_validation import validate_glb, written_by_the_project  # noqa: E402


@pytest.fixture(autouse=True)
def glb_files_valid(request):
    """Every GLB the project writes into a test's ``tmp_path`` passes the glTF-Validator."""
    folder = request.getfixturevalue("tmp_path") if "tmp_path" in request.fixturenames else None
    yield
    if folder is not None:
        validate_glb([p for p in sorted(folder.rglob("*.glb")) if written_by_the_project(p)])
