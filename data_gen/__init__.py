"""Deterministic procedural meshes and textures with analytic ground truth.

``default_model`` builds the built-in high-resolution model (the Stanford bunny shipped
with pymeshlab, Loop-refined past 3.5M triangles, with seeded procedural scales);
``analytic`` has small shapes with exactly known normals for tests; ``layered`` the
layered hard cases of the baker (an eyeball in its socket, a mouth interior, cloth over
a body, nested shells with a closed-form outer normal).
"""

from data_gen.analytic import displaced_plane, displaced_sphere, flat_plane
from data_gen.default_model import bunny_path, default_model, default_model_path

__all__ = [
    "displaced_plane",
    "displaced_sphere",
    "flat_plane",
    "default_model",
    "default_model_path",
    "bunny_path",
]
