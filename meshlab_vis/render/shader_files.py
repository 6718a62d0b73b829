"""GLSL sources shipped in ``meshlab_vis/render/shaders`` (read once, cached)."""

from __future__ import annotations

from functools import lru_cache
from importlib import resources


@lru_cache(maxsize=None)
def glsl(name: str) -> str:
    """The text of ``shaders/<name>.glsl``."""
    return resources.files("meshlab_vis.render").joinpath("shaders", f"{name}.glsl").read_text(encoding="utf-8")
