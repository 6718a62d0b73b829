"""The Khronos glTF-Validator (npm ``gltf-validator``, run under node) as a test helper:
every GLB the project writes in a test must pass it with 0 errors and 0 warnings."""

from __future__ import annotations

import os

import pytest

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
    """Whether a GLB file carries the project's ``asset.generator`` (the files tests build
    by hand as reader inputs, some broken on purpose, do not)."""
    import json
    import struct

    data = path.read_bytes()
    if len(data) < 20 or data[:4] != b"glTF":
        return False
    length = struct.unpack_from("<I", data, 12)[0]
    try:
        doc = json.loads(data[20:20 + length])
    except ValueError:
        return False
    return isinstance(doc, dict) and doc.get("asset", {}).get("generator") == "meshlab_vis"
