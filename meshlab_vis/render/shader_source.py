"""Loading GLSL snippets from ``render/shaders`` (importlib.resources, cached)."""

from __future__ import annotations

from functools import lru_cache
from importlib import resources


@lru_cache(maxsize=None)
def load_shader(name: str) -> str:
    """Source of ``shaders/<name>.glsl``."""
    return resources.files("meshlab_vis.render.shaders").joinpath(f"{name}.glsl").read_text(encoding="utf-8")
