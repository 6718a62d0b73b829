"""MTL material libraries (the materials of an OBJ file): ``newmtl``, ``Kd``, ``d`` /
``Tr`` and ``map_Kd``.

A ``map_Kd`` line may carry options before the file name (``-s 1 1 1``, ``-o ...``,
``-bm 0.5``, ``-clamp on`` ...: read past; the texture's scale and offset are not
applied) and the name may contain spaces. Its path is relative to the MTL file. A
texture that is missing or unreadable is left out with a warning naming it.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from meshlab_vis.errors import MeshError
from meshlab_vis.io.textures import load_texture_file
from meshlab_vis.mesh import Material, as_material

#: map_* options and how many values follow each (``None``: 1 to 3 numbers).
_OPTION_ARGS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                "-imfchan": 1, "-texres": 1, "-type": 1, "-mm": 2, "-o": None, "-s": None, "-t": None}
_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def map_file_name(rest: str) -> str:
    """The file name of a ``map_*`` statement after its options (spaces kept)."""
    tokens = re.finditer(r"\S+", rest)
    for tok in tokens:
        word = tok.group(0)
        arity = _OPTION_ARGS.get(word.lower())
        if arity is None and word.lower() not in _OPTION_ARGS:
            return rest[tok.start():].strip()
        if arity is None:  # 1 to 3 numbers
            taken = 0
            while taken < 3:
                nxt = next(tokens, None)
                if nxt is None:
                    return ""
                if not _NUMBER.match(nxt.group(0)):
                    return rest[nxt.start():].strip() if taken else ""
                taken += 1
        else:
            for _ in range(arity):
                if next(tokens, None) is None:
                    return ""
    return ""


def _floats(words: list[str], line: int, key: str) -> list[float]:
    try:
        values = [float(w) for w in words]
    except ValueError:
        raise MeshError(f"MTL line {line}: '{key}' needs numbers, got {' '.join(words)!r}") from None
    if not values or not np.isfinite(values).all():
        raise MeshError(f"MTL line {line}: '{key}' needs finite numbers, got {' '.join(words)!r}")
    return values


def parse_mtl(text: str, base_dir: Path | None) -> dict[str, Material]:
    """Materials of an MTL file by name (textures looked up under ``base_dir``; None: no
    files are read and every texture is reported missing)."""
    found: dict[str, dict] = {}
    current = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split(None, 1)
        key, rest = parts[0], (parts[1] if len(parts) > 1 else "")
        low = key.lower()
        if low == "newmtl":
            current = {"name": rest.strip(), "kd": [1.0, 1.0, 1.0], "d": 1.0, "map": None, "line": number}
            found[current["name"]] = current
        elif current is None:
            continue  # statements before the first newmtl belong to no material
        elif low == "kd":
            words = rest.split()
            if words and words[0].lower() in ("spectral", "xyz"):
                continue  # spectral / CIE XYZ colours: rare; the default colour stays
            values = _floats(words, number, key)
            if len(values) == 2:
                raise MeshError(f"MTL line {number}: 'Kd' needs 1 or 3 numbers, got 2")
            current["kd"] = (values * 3)[:3] if len(values) == 1 else values[:3]
        elif low == "d":
            words = [w for w in rest.split() if w != "-halo"]
            current["d"] = _floats(words[:1], number, key)[0]
        elif low == "tr":
            current["d"] = 1.0 - _floats(rest.split()[:1], number, key)[0]
        elif low == "map_kd":
            name = map_file_name(rest)
            if not name:
                raise MeshError(f"MTL line {number}: 'map_Kd' without a file name")
            current["map"] = name
    materials = {}
    for name, spec in found.items():
        texture = None
        if spec["map"] is not None:
            texture = load_texture_file(base_dir, spec["map"], f"MTL material '{name}'")
        color = np.clip(np.append(np.asarray(spec["kd"], np.float64), spec["d"]), 0.0, 1.0)
        materials[name] = as_material(name, color, texture=texture,
                                      texture_source=spec["map"] if texture is not None else None)
    return materials
